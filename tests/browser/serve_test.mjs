// Browser test: headless Debian chromium (playwright-core, no browser download)
// against `scadas serve`. Types a recommendation request, sees the pending
// proposal, presses Confirm and sees the set speed change; checks that the
// microphone is heard on board with no Web Speech API; then restarts the server under the open page
// (SIGINT, same port: a car's ignition cycle) and checks the page shows and
// speaks the new conversation's turns, the old dialogue marked as earlier;
// saves a screenshot.
//   node serve_test.mjs --scadas build/scadas --artifacts build/artifacts [--no-sim]
// Exit 77 (CTest: skipped) only when no chromium is installed.
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { artifactPath, exitOf, launch, log, opt, skipWithoutChromium, startScadas, stop } from './harness.mjs';

skipWithoutChromium();
const args = process.argv.slice(2);
const scadas = opt('--scadas', 'build/scadas');
const artifacts = opt('--artifacts', 'build/artifacts');
const noSim = args.includes('--no-sim') || process.env.SCADAS_BROWSER_NO_SIM === '1';
const started = Date.now();

const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'scadas-browser-'));
// --speech browser: this test hears the replies through speechSynthesis
// (speech_test.mjs hears the on-board audio).
const serveArgs = ['serve', '--port', '0', '--memory', path.join(tmp, 'memory.db'), '--scenario', 'downtown',
  '--speech', 'browser'];
if (noSim) serveArgs.push('--no-sim');
else serveArgs.push('--weather', 'fog');
// Starts `scadas serve` on `port` (0: any); its `url` resolves to its URL.
function startServer(port) {
  const a = serveArgs.slice();
  a[a.indexOf('--port') + 1] = String(port);
  return startScadas(scadas, a, /listening on (http:\/\/\S+)/);
}
let server = startServer(0);
let browser = null;
let failed = false;

function fail(message) { throw new Error(message); }

try {
  const url = await server.url;
  log('server at', url);

  const context = await launch(path.join(tmp, 'profile'));
  browser = context;
  const page = await context.newPage();
  const hadSpeech = await page.evaluate(() => 'webkitSpeechRecognition' in window || 'SpeechRecognition' in window)
    .catch(() => false);
  // This is the browser without the Web Speech API the issue names: whatever
  // this chromium build exposes, recognition is removed before the page runs.
  await context.addInitScript(() => { delete window.SpeechRecognition; delete window.webkitSpeechRecognition; });
  page.on('console', (m) => { if (m.type() === 'error') log('page console error:', m.text()); });
  page.on('pageerror', (e) => { failed = true; log('page error:', e.message); });
  await page.goto(url);
  await page.waitForFunction(() => document.getElementById('link').textContent === 'connected', null, { timeout: 15000 });
  log('page connected (chromium had speech recognition:', hadSpeech, ')');

  // No Web Speech API, yet push-to-talk works: the server hears it on board.
  await page.waitForFunction(() => document.getElementById('voice').dataset.state === 'onboard', null, { timeout: 10000 })
    .catch(() => {});
  const voice = await page.textContent('#voice');
  if (!/heard on board/i.test(voice)) fail(`on-board voice notice missing, got "${voice}"`);
  if (await page.isDisabled('#mic')) fail('the mic button should work without the Web Speech API (heard on board)');
  log('voice notice:', voice);

  if (!noSim) {
    // The camera frame arrives over the WebSocket as JPEG.
    await page.waitForFunction(() => {
      const img = document.getElementById('frame');
      return img.getAttribute('src') && img.naturalWidth > 0;
    }, null, { timeout: 30000 });
    log('camera frame shown');
  }
  async function say(words) {
    const n = await page.locator('.msg.car').count();
    const asked = Date.now();
    await page.fill('#text', words);
    await page.press('#text', 'Enter');
    await page.waitForFunction((k) => document.querySelectorAll('.msg.car').length > k, n, { timeout: 20000 });
    log(`reply on the page ${Date.now() - asked} ms after Enter`);
    return page.locator('.msg.car .bubble').last().textContent();
  }
  const proposalShown = () => page.waitForSelector('#proposal:not([hidden])', { timeout: 3000 }).then(() => true, () => false);
  let reply = await say('what speed do you recommend for this road');
  log('reply:', reply);
  if (!/recommend|already/i.test(reply)) fail(`the reply is not a recommendation: ${reply}`);
  if (!(await proposalShown())) {
    // The set speed already matched the recommendation: move it away, then ask again.
    log('no proposal (the set speed already fits); setting 20 first');
    await say('set the speed to 20');
    if (!(await proposalShown())) fail('no proposal for "set the speed to 20"');
    await page.click('#confirm');
    await page.waitForFunction(() => document.getElementById('setspeed').textContent.trim() === '20', null, { timeout: 20000 });
    reply = await say('what speed do you recommend for this road');
    log('reply:', reply);
    if (!/recommend/i.test(reply)) fail(`the reply is not a recommendation: ${reply}`);
    if (!(await proposalShown())) fail(`no pending proposal after the recommendation: ${reply}`);
  }
  if (!noSim) {
    // serve reads the camera frame with the vision module, as chat does.
    const scene = await page.locator('.msg.car .trace .scene').first().textContent().catch(() => '');
    if (!/read from the camera/.test(scene)) fail(`the recommendation's scene was not read from the camera: "${scene}"`);
    log(scene);
  }
  const before = (await page.textContent('#setspeed')).trim();
  const proposalText = await page.textContent('#proposal-text');
  const m = proposalText.match(/Set speed to (\d+)/);
  if (!m) fail(`no set_speed proposal shown: "${proposalText}"`);
  const proposed = m[1];
  log('proposal:', proposalText, '(set speed before:', before + ')');
  await page.screenshot({ path: artifactPath(artifacts, 'serve-proposal.png') });  // Confirm / Cancel showing
  const t0 = Date.now();
  await page.click('#confirm');
  await page.waitForFunction((v) => document.getElementById('setspeed').textContent.trim() === v, proposed, { timeout: 20000 });
  log(`set speed on the page is now ${proposed} (${Date.now() - t0} ms after Confirm)`);
  await page.waitForSelector('#proposal[hidden]', { state: 'attached', timeout: 10000 });
  const command = await page.locator('.trace').last().textContent();
  if (!/command: set_speed .* applied/.test(command)) fail(`no applied command in the trace: ${command}`);

  // A second page sees the same vehicle and the dialogue so far.
  const second = await context.newPage();
  await second.goto(url);
  await second.waitForFunction((v) => document.getElementById('setspeed').textContent.trim() === v, proposed, { timeout: 15000 });
  const secondTurns = await second.locator('.msg.car').count();
  if (secondTurns < 2) fail(`the second page shows ${secondTurns} turns, expected the dialogue so far`);
  await second.close();
  log('a second page shows the same set speed and', secondTurns, 'turns');

  // The server restarts under the open page, on the same port: the new one
  // numbers its turns from 1 again, under a new conversation id.
  const earlierTurns = await page.locator('.msg.car').count();
  const port = new URL(url).port;
  server.proc.kill('SIGINT');
  const code = await exitOf(server.proc);
  if (code !== 0) fail(`scadas serve exited with ${code} on SIGINT, expected 0`);
  if (!/scadas serve: stopped/.test(server.log())) fail('scadas serve did not say it stopped');
  await page.waitForFunction(() => document.getElementById('link').textContent === 'disconnected', null, { timeout: 10000 });
  log('server stopped on SIGINT (exit 0); the page shows disconnected');
  server = startServer(port);
  await server.url;
  await page.waitForFunction(() => document.getElementById('link').textContent === 'connected', null, { timeout: 30000 });
  log('restarted server on port', port, '; the page reconnected');
  reply = await say('what is my set speed');
  log('reply after the restart:', reply);
  if (!/speed/i.test(reply)) fail(`the first reply after the restart is not about the speed: ${reply}`);
  const spoken = await page.evaluate(() => window.__spoken[window.__spoken.length - 1].text);
  if (spoken !== reply) fail(`the page spoke "${spoken}", not the new reply "${reply}"`);
  const earlier = await page.locator('.msg.car.earlier').count();
  if (earlier !== earlierTurns) fail(`${earlier} replies marked earlier, expected the ${earlierTurns} from before the restart`);
  if ((await page.locator('.divider').count()) !== 1) fail('no divider between the two conversations');
  log(`the new turn is shown and spoken; the ${earlier} earlier replies are marked as such`);

  if (!noSim) await page.waitForTimeout(600);  // one more camera frame, for the screenshot
  const shot = artifactPath(artifacts, 'serve.png');
  await page.screenshot({ path: shot });
  log('screenshot:', shot);
  if (failed) fail('the page threw an error (see above)');
  console.log(`PASS browser_serve_test (${noSim ? 'virtual vehicle' : 'SUMO downtown'}) in ${((Date.now() - started) / 1000).toFixed(1)} s`);
} catch (e) {
  failed = true;
  console.error('FAIL:', e.message);
  console.error('server log:\n' + server.log().slice(-4000));
} finally {
  if (browser) await browser.close().catch(() => {});
  await stop(server.proc);
  fs.rmSync(tmp, { recursive: true, force: true });
}
process.exit(failed ? 1 : 0);
