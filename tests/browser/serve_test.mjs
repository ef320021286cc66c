// Browser test: headless Debian chromium (playwright-core, no browser download)
// against `scadas serve`. Types a recommendation request, sees the pending
// proposal, presses Confirm and sees the set speed change; checks the
// voice-unavailable notice; then restarts the server under the open page
// (SIGINT, same port: a car's ignition cycle) and checks the page shows and
// speaks the new conversation's turns, the old dialogue marked as earlier;
// saves a screenshot.
//   node serve_test.mjs --scadas build/scadas --artifacts build/artifacts [--no-sim]
// Exit 77 (CTest: skipped) only when no chromium is installed.
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';

const args = process.argv.slice(2);
const opt = (name, def) => { const i = args.indexOf(name); return i >= 0 ? args[i + 1] : def; };
const scadas = opt('--scadas', 'build/scadas');
const artifacts = opt('--artifacts', 'build/artifacts');
const noSim = args.includes('--no-sim') || process.env.SCADAS_BROWSER_NO_SIM === '1';
const chromiumPath = process.env.SCADAS_CHROMIUM || '/usr/bin/chromium';
const started = Date.now();
const log = (...a) => console.log(`[${((Date.now() - started) / 1000).toFixed(1)}s]`, ...a);

if (!fs.existsSync(chromiumPath)) {
  console.log(`SKIP: no chromium at ${chromiumPath} (scripts/setup.sh installs Debian's chromium)`);
  process.exit(77);
}
const { chromium } = await import('playwright-core');

fs.mkdirSync(artifacts, { recursive: true });
const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'scadas-browser-'));
const serveArgs = ['serve', '--port', '0', '--memory', path.join(tmp, 'memory.db'), '--scenario', 'downtown'];
if (noSim) serveArgs.push('--no-sim');
else serveArgs.push('--weather', 'fog');
let serverLog = '';
// Starts `scadas serve` on `port` (0: any); resolves to its URL.
function startServer(port) {
  const a = serveArgs.slice();
  a[a.indexOf('--port') + 1] = String(port);
  log('starting', scadas, a.join(' '));
  const proc = spawn(scadas, a, { stdio: ['ignore', 'pipe', 'pipe'] });
  proc.stderr.on('data', (d) => { serverLog += d; });
  const url = new Promise((resolve, reject) => {
    let out = '';
    const timer = setTimeout(() => reject(new Error('scadas serve printed no URL within 90 s')), 90000);
    proc.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/listening on (http:\/\/\S+)/);
      if (m) { clearTimeout(timer); resolve(m[1]); }
    });
    proc.on('exit', (code) => { clearTimeout(timer); reject(new Error(`scadas serve exited early (${code}): ${serverLog}`)); });
  });
  return { proc, url };
}
const exitOf = (proc) => new Promise((r) => { if (proc.exitCode !== null) r(proc.exitCode); else proc.on('exit', (code, sig) => r(code ?? sig)); });
let server = startServer(0);
let browser = null;
let failed = false;

function fail(message) { throw new Error(message); }

try {
  const url = await server.url;
  log('server at', url);

  // A fresh profile each run (playwright passes it as --user-data-dir).
  const context = await chromium.launchPersistentContext(path.join(tmp, 'profile'), {
    executablePath: chromiumPath,
    headless: true,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync'],
    viewport: { width: 1280, height: 800 },  // a tablet in landscape
  });
  browser = context;
  const page = await context.newPage();
  const hadSpeech = await page.evaluate(() => 'webkitSpeechRecognition' in window || 'SpeechRecognition' in window)
    .catch(() => false);
  // This is the browser without the Web Speech API the issue names: whatever
  // this chromium build exposes, recognition is removed before the page runs.
  await context.addInitScript(() => { delete window.SpeechRecognition; delete window.webkitSpeechRecognition; });
  // What the page speaks, recorded instead of played (headless has no audio).
  await context.addInitScript(() => {
    window.__spoken = [];
    const record = (u) => { window.__spoken.push(u.text); };
    if (window.speechSynthesis) {
      window.speechSynthesis.speak = record;
      window.speechSynthesis.cancel = () => {};
    } else {
      window.speechSynthesis = { speak: record, cancel() {} };
      if (!window.SpeechSynthesisUtterance) window.SpeechSynthesisUtterance = function (t) { this.text = t; };
    }
  });
  page.on('console', (m) => { if (m.type() === 'error') log('page console error:', m.text()); });
  page.on('pageerror', (e) => { failed = true; log('page error:', e.message); });
  await page.goto(url);
  await page.waitForFunction(() => document.getElementById('link').textContent === 'connected', null, { timeout: 15000 });
  log('page connected (chromium had speech recognition:', hadSpeech, ')');

  const voice = await page.textContent('#voice');
  if (!/voice input is unavailable/i.test(voice)) fail(`voice notice missing, got "${voice}"`);
  if (!(await page.isDisabled('#mic'))) fail('the mic button should be disabled without the Web Speech API');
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
  await page.screenshot({ path: path.join(artifacts, 'serve-proposal.png') });  // Confirm / Cancel showing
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
  if (!/scadas serve: stopped/.test(serverLog)) fail('scadas serve did not say it stopped');
  await page.waitForFunction(() => document.getElementById('link').textContent === 'disconnected', null, { timeout: 10000 });
  log('server stopped on SIGINT (exit 0); the page shows disconnected');
  server = startServer(port);
  await server.url;
  await page.waitForFunction(() => document.getElementById('link').textContent === 'connected', null, { timeout: 30000 });
  log('restarted server on port', port, '; the page reconnected');
  reply = await say('what is my set speed');
  log('reply after the restart:', reply);
  if (!/speed/i.test(reply)) fail(`the first reply after the restart is not about the speed: ${reply}`);
  const spoken = await page.evaluate(() => window.__spoken[window.__spoken.length - 1]);
  if (spoken !== reply) fail(`the page spoke "${spoken}", not the new reply "${reply}"`);
  const earlier = await page.locator('.msg.car.earlier').count();
  if (earlier !== earlierTurns) fail(`${earlier} replies marked earlier, expected the ${earlierTurns} from before the restart`);
  if ((await page.locator('.divider').count()) !== 1) fail('no divider between the two conversations');
  log(`the new turn is shown and spoken; the ${earlier} earlier replies are marked as such`);

  if (!noSim) await page.waitForTimeout(600);  // one more camera frame, for the screenshot
  const shot = path.join(artifacts, 'serve.png');
  await page.screenshot({ path: shot });
  log('screenshot:', shot);
  if (failed) fail('the page threw an error (see above)');
  console.log(`PASS browser_serve_test (${noSim ? 'virtual vehicle' : 'SUMO downtown'}) in ${((Date.now() - started) / 1000).toFixed(1)} s`);
} catch (e) {
  failed = true;
  console.error('FAIL:', e.message);
  console.error('server log:\n' + serverLog.slice(-4000));
} finally {
  if (browser) await browser.close().catch(() => {});
  const last = server.proc;
  last.kill('SIGTERM');
  await new Promise((r) => { const t = setTimeout(() => { last.kill('SIGKILL'); r(); }, 10000); last.on('exit', () => { clearTimeout(t); r(); }); if (last.exitCode !== null) r(); });
  fs.rmSync(tmp, { recursive: true, force: true });
}
process.exit(failed ? 1 : 0);
