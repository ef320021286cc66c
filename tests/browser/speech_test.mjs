// Browser test of the voice on board: two tablets (two headless chromiums)
// on one `scadas serve --no-sim` (--speech onboard, the default), each with
// a fake microphone playing a WAV that espeak-ng spoke (speak_wav). Holding
// push-to-talk on tablet A streams "set the speed to sixty" over the
// WebSocket; the server hears it on board, and both tablets show the
// driver's turn and the proposal, and A plays the reply's audio. Holding
// push-to-talk on tablet B says "yes": the set speed on both becomes 60.
//   node speech_test.mjs --scadas build/scadas --speak build/tests/speak_wav --artifacts DIR
// Exit 77 (CTest: skipped) only when no chromium is installed.
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { artifactPath, launch, log, opt, skipWithoutChromium, startScadas, stop } from './harness.mjs';

skipWithoutChromium();
const scadas = opt('--scadas', 'build/scadas');
const speak = opt('--speak', 'build/tests/speak_wav');
const artifacts = opt('--artifacts', 'build/artifacts');
const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'scadas-speech-browser-'));
function fail(message) { throw new Error(message); }

// The words each tablet's microphone hears, and how long (s) to hold the button.
function say(name, words) {
  const wav = path.join(tmp, name + '.wav');
  // 3 s of silence first: the page opens the microphone (and the fake one
  // starts its file) when the button goes down, and its capture takes a
  // moment (over 1.5 s on a loaded machine under the sanitizers).
  const seconds = parseFloat(execFileSync(speak, [wav, words, 'en-us', '3']).toString());
  return { wav, seconds };
}
const request = say('request', 'set the speed to sixty');
const yes = say('yes', 'yes');
log('spoken:', request.seconds.toFixed(2), 's and', yes.seconds.toFixed(2), 's');

const server = startScadas(scadas, ['serve', '--port', '0', '--no-sim', '--scenario', 'highway',
  '--memory', path.join(tmp, 'memory.db')], /listening on (http:\/\/\S+)/);
const contexts = [];
let failed = false;
try {
  const url = await server.url;
  log('server at', url);
  async function tablet(name, mic) {
    const ctx = await launch(path.join(tmp, 'profile-' + name), [
      '--use-fake-ui-for-media-stream', '--use-fake-device-for-media-stream',
      '--use-file-for-fake-audio-capture=' + mic.wav + '%noloop', '--autoplay-policy=no-user-gesture-required']);
    contexts.push(ctx);
    // Every reply audio the page plays, recorded (headless has no speakers).
    await ctx.addInitScript(() => {
      window.__played = [];
      const play = HTMLMediaElement.prototype.play;
      HTMLMediaElement.prototype.play = function () {
        window.__played.push({ src: this.src, t: performance.now() });
        return play.call(this).catch(() => {});
      };
    });
    const page = await ctx.newPage();
    page.on('pageerror', (e) => { failed = true; log(name, 'page error:', e.message); });
    page.on('console', (m) => { if (m.type() === 'error') log(name, 'console error:', m.text()); });
    await page.goto(url);
    await page.waitForFunction(() => document.getElementById('voice').dataset.state === 'onboard', null, { timeout: 15000 });
    return page;
  }
  const a = await tablet('A', request);
  const b = await tablet('B', yes);
  log('both tablets connected, push-to-talk heard on board');

  async function hold(page, seconds) {
    await page.locator('#mic').hover();
    await page.mouse.down();
    await page.waitForTimeout(Math.round(seconds * 1000) + 1000);
    await page.mouse.up();
  }
  const youSaid = (page) => page.$$eval('.msg.you .bubble', (els) => els.map((e) => e.textContent));

  await hold(a, request.seconds);
  for (const [name, page] of [['A', a], ['B', b]]) {
    await page.waitForFunction(() => !document.getElementById('proposal').hidden, null, { timeout: 20000 })
      .catch(async () => fail(`tablet ${name}: no proposal after push-to-talk (voice: "${await page.textContent('#voice')}", ` +
        `dialogue: ${JSON.stringify(await page.$$eval('.msg .bubble', (els) => els.map((e) => e.textContent)))})`));
    const said = await youSaid(page);
    log(name, 'driver turn:', JSON.stringify(said), 'proposal:', await page.textContent('#proposal-text'));
    if (!said.some((s) => /speed.*sixty/.test(s))) fail(`tablet ${name}: transcript missing, got ${JSON.stringify(said)}`);
    if (!/60/.test(await page.textContent('#proposal-text'))) fail(`tablet ${name}: the proposal is not 60`);
  }
  await a.waitForFunction(() => window.__played.length > 0, null, { timeout: 10000 })
    .catch(() => fail('tablet A played no reply audio'));
  const playedA = await a.evaluate(() => window.__played.length);
  log('tablet A played', playedA, 'reply audio clip(s)');

  await hold(b, yes.seconds);
  for (const [name, page] of [['A', a], ['B', b]]) {
    await page.waitForFunction(() => document.getElementById('setspeed').textContent === '60', null, { timeout: 20000 })
      .catch(async () => fail(`tablet ${name}: set speed is ${await page.textContent('#setspeed')} after "yes", not 60`));
  }
  log('"yes" spoken on tablet B applied it: set speed 60 on both tablets');
  await a.screenshot({ path: artifactPath(artifacts, 'speech_tablet_a.png') });
  if (failed) fail('the page threw');
  console.log('speech browser test: 1 passed, 0 failed');
} catch (e) {
  console.error('FAIL:', e.message);
  console.error(server.log().slice(-2000));
  process.exitCode = 1;
} finally {
  for (const c of contexts) await c.close().catch(() => {});
  await stop(server.proc);
  fs.rmSync(tmp, { recursive: true, force: true });
}
