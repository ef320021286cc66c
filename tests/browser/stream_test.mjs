// Browser test of a streamed reply: `scadas serve --backend openai` against
// `scadas test-server --paper-pace` (the scripted model over real HTTP, first
// token after 0.5 s, then 30 tokens/s). Asks for a recommendation and checks
// that the page shows the reply's first sentence in a live bubble and starts
// speaking it before the turn is complete, that what it speaks adds up to the
// reply (nothing said twice, nothing left out), and that the proposal still
// waits for Confirm.
//   node stream_test.mjs --scadas build/scadas [--artifacts build/artifacts]
// Exit 77 (CTest: skipped) only when no chromium is installed.
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { artifactPath, launch, log, opt, skipWithoutChromium, startScadas, stop } from './harness.mjs';

skipWithoutChromium();
const scadas = opt('--scadas', 'build/scadas');
const artifacts = opt('--artifacts', 'build/artifacts');
const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'scadas-stream-'));
const model = startScadas(scadas, ['test-server', '--port', '0', '--paper-pace'], /listening on (http:\/\/\S+\/v1)/);
let server = null;
let context = null;
let failed = false;
const fail = (message) => { throw new Error(message); };

try {
  const baseUrl = await model.url;
  log('test model at', baseUrl);
  // No turn deadline: this test is about streaming at the paper's pace, which
  // the default 2 s deadline answers on board instead.
  server = startScadas(scadas, ['--backend', 'openai', '--base-url', baseUrl, '--no-memory',
    '--turn-deadline', '0', 'serve', '--port', '0', '--no-sim', '--speech', 'browser'],
  /listening on (http:\/\/\S+)/);
  const url = await server.url;
  context = await launch(path.join(tmp, 'profile'));
  const page = await context.newPage();
  page.on('pageerror', (e) => { failed = true; log('page error:', e.message); });
  await page.goto(url);
  await page.waitForFunction(() => document.getElementById('link').textContent === 'connected', null, { timeout: 15000 });

  // When the live bubble first shows text, and when the turn's own bubble appears.
  await page.evaluate(() => {
    window.__marks = { firstLive: null, turnShown: null, liveText: '' };
    const cars = () => document.querySelectorAll('.msg.car:not(.live)').length;
    const before = cars();
    new MutationObserver(() => {
      const live = document.querySelector('.msg.car.live .bubble');
      if (live && live.textContent && window.__marks.firstLive === null) {
        window.__marks.firstLive = performance.now();
        window.__marks.liveText = live.textContent;
      }
      if (cars() > before && window.__marks.turnShown === null) window.__marks.turnShown = performance.now();
    }).observe(document.getElementById('dialogue'), { childList: true, subtree: true, characterData: true });
  });
  await page.fill('#text', 'what speed do you recommend for this road');
  const asked = await page.evaluate(() => { window.__spoken = []; return performance.now(); });
  await page.press('#text', 'Enter');
  await page.waitForFunction(() => window.__marks.turnShown !== null, null, { timeout: 30000 });
  const marks = await page.evaluate(() => window.__marks);
  const spoken = await page.evaluate(() => window.__spoken);
  const reply = await page.locator('.msg.car .bubble').last().textContent();
  log('reply:', reply);
  if (marks.firstLive === null) fail('no sentence was shown before the turn was complete (no live bubble)');
  if (!(marks.firstLive <= marks.turnShown)) fail('the live sentence came after the turn');
  if (spoken.length === 0) fail('the page spoke nothing');
  const firstWord = spoken[0].t - asked;
  const whole = marks.turnShown - asked;
  log(`first sentence shown ${Math.round(marks.firstLive - asked)} ms and spoken ${Math.round(firstWord)} ms after Enter; ` +
    `the whole turn ${Math.round(whole)} ms (${spoken.length} utterances)`);
  if (!(spoken[0].t < marks.turnShown)) fail('speaking began only when the turn was complete');
  if (!reply.startsWith(marks.liveText)) fail(`the live text "${marks.liveText}" is not the start of the reply "${reply}"`);
  const said = spoken.map((s) => s.text).join(' ');
  if (said !== reply) fail(`the page spoke "${said}", the reply is "${reply}"`);
  // Streaming changes when the words come, not what needs the driver's yes.
  await page.waitForSelector('#proposal:not([hidden])', { timeout: 3000 }).catch(() => fail('no pending proposal'));
  const setBefore = (await page.textContent('#setspeed')).trim();
  await page.waitForTimeout(1000);
  if ((await page.textContent('#setspeed')).trim() !== setBefore) fail('the set speed changed with no Confirm');
  await page.screenshot({ path: artifactPath(artifacts, 'serve-stream.png') });
  if (failed) fail('the page threw an error (see above)');
  console.log(`PASS browser_stream_test: first word spoken ${Math.round(firstWord)} ms after Enter, whole turn ${Math.round(whole)} ms`);
} catch (e) {
  failed = true;
  console.error('FAIL:', e.message);
  if (server) console.error('server log:\n' + server.log().slice(-4000));
  console.error('test model log:\n' + model.log().slice(-2000));
} finally {
  if (context) await context.close().catch(() => {});
  if (server) await stop(server.proc);
  await stop(model.proc);
  fs.rmSync(tmp, { recursive: true, force: true });
}
process.exit(failed ? 1 : 0);
