// What the browser tests share: headless Debian chromium (playwright-core, no
// browser download), a scadas process that prints its URL, and speech
// recorded instead of played (headless has no audio).
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';

export const chromiumPath = process.env.SCADAS_CHROMIUM || '/usr/bin/chromium';

const started = Date.now();
export const log = (...a) => console.log(`[${((Date.now() - started) / 1000).toFixed(1)}s]`, ...a);
export const elapsed = () => ((Date.now() - started) / 1000).toFixed(1);

export function opt(name, def) {
  const args = process.argv.slice(2);
  const i = args.indexOf(name);
  return i >= 0 ? args[i + 1] : def;
}

// Exit 77 (CTest: skipped) only when no chromium is installed.
export function skipWithoutChromium() {
  if (fs.existsSync(chromiumPath)) return;
  console.log(`SKIP: no chromium at ${chromiumPath} (scripts/setup.sh installs Debian's chromium)`);
  process.exit(77);
}

// Starts `scadas ...args` and resolves `url` to the first match of `pattern`
// in its stdout (group 1). `log()` is everything it wrote to stderr.
export function startScadas(scadas, args, pattern) {
  let errors = '';
  log('starting', scadas, args.join(' '));
  const proc = spawn(scadas, args, { stdio: ['ignore', 'pipe', 'pipe'] });
  proc.stderr.on('data', (d) => { errors += d; });
  const url = new Promise((resolve, reject) => {
    let out = '';
    const timer = setTimeout(() => reject(new Error(`scadas ${args.join(' ')} printed no URL within 90 s`)), 90000);
    proc.stdout.on('data', (d) => {
      out += d;
      const m = out.match(pattern);
      if (m) { clearTimeout(timer); resolve(m[1]); }
    });
    proc.on('exit', (code) => { clearTimeout(timer); reject(new Error(`scadas ${args[0]} exited early (${code}): ${errors}`)); });
  });
  return { proc, url, log: () => errors };
}

export const exitOf = (proc) => new Promise((r) => {
  if (proc.exitCode !== null) r(proc.exitCode); else proc.on('exit', (code, sig) => r(code ?? sig));
});

// SIGTERM, then SIGKILL after 10 s.
export function stop(proc) {
  proc.kill('SIGTERM');
  return new Promise((r) => {
    const t = setTimeout(() => { proc.kill('SIGKILL'); r(); }, 10000);
    proc.on('exit', () => { clearTimeout(t); r(); });
    if (proc.exitCode !== null) r();
  });
}

// A fresh profile each run (playwright passes it as --user-data-dir). Every
// page of the context records what it speaks in window.__spoken, each entry
// {text, t} with t the page's performance.now() when speak() was called.
// `extraArgs`: more chromium flags (the speech test's fake microphone).
export async function launch(profileDir, extraArgs = []) {
  const { chromium } = await import('playwright-core');
  const context = await chromium.launchPersistentContext(profileDir, {
    executablePath: chromiumPath,
    headless: true,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync', ...extraArgs],
    viewport: { width: 1280, height: 800 },  // a tablet in landscape
  });
  await context.addInitScript(() => {
    window.__spoken = [];
    const record = (u) => { window.__spoken.push({ text: u.text, t: performance.now() }); };
    if (window.speechSynthesis) {
      window.speechSynthesis.speak = record;
      window.speechSynthesis.cancel = () => {};
    } else {
      window.speechSynthesis = { speak: record, cancel() {} };
      if (!window.SpeechSynthesisUtterance) window.SpeechSynthesisUtterance = function (t) { this.text = t; };
    }
  });
  return context;
}

export function artifactPath(dir, name) {
  fs.mkdirSync(dir, { recursive: true });
  return path.join(dir, name);
}
