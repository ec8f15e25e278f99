// One live session for the benchmark (scripts/bench-live.sh): starts `gairl serve` (default
// settings but the seed, the task and the session length), opens the page in Debian's chromium at
// 1280×720, dismisses the first-visit guide and lets the scripted person (person.mjs) press keys
// in it — or sit idle — until the run finishes. Writes OUT/result.json and prints one line:
// the final evaluation, the demonstrations' return, presses, press-to-acknowledge latency
// (median, p99, from the page's POST to its answer) and the shown frame rate vs the requested.
//   node tests/web/bench-live.mjs GAIRL OUT --seed S [--person active|idle] [--task ENV]
//        [--minutes M] [--config FILE] [--deadline-min D] [-- more gairl serve arguments]
import { spawn } from 'node:child_process';
import { createRequire } from 'node:module';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { ScriptedPerson } from './person.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
const root = path.resolve(here, '../..');
const require = createRequire(path.join(root, 'web', 'package.json'));
const { chromium } = require('playwright-core');

function parseArgs(argv) {
  const o = { person: 'active', task: 'CartPole-v1', minutes: null, config: null, deadline: null, extra: [] };
  const [gairl, out, ...rest] = argv;
  for (let i = 0; i < rest.length; i++) {
    const a = rest[i], v = rest[i + 1];
    if (a === '--') { o.extra = rest.slice(i + 1); break; }
    if (!['--seed', '--person', '--task', '--minutes', '--config', '--deadline-min'].includes(a) || v === undefined)
      throw new Error(`unknown argument ${a} (or it lacks its value)`);
    if (a === '--seed') o.seed = Number(v);
    if (a === '--person') o.person = v;
    if (a === '--task') o.task = v;
    if (a === '--minutes') o.minutes = Number(v);
    if (a === '--config') o.config = v;
    if (a === '--deadline-min') o.deadline = Number(v);
    i++;
  }
  if (!gairl || !out || !Number.isInteger(o.seed) || o.seed < 0) throw new Error('usage: bench-live.mjs GAIRL OUT --seed S [...]');
  if (!['active', 'idle'].includes(o.person)) throw new Error(`--person must be active or idle (got ${o.person})`);
  if (o.minutes !== null && !(o.minutes >= 1 && o.minutes <= 120)) throw new Error(`--minutes must be 1–120 (got ${o.minutes})`);
  return { gairl, out: path.resolve(out), ...o };
}
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const quantile = (xs, q) => {
  if (!xs.length) return null;
  const s = [...xs].sort((a, b) => a - b);
  return s[Math.min(s.length - 1, Math.floor(q * s.length))];
};
const helpText = (gairl) => new Promise((resolve) => {
  const c = spawn(gairl, ['serve', '--help']);
  let t = '';
  c.stdout.on('data', (d) => { t += d; });
  c.on('exit', () => resolve(t));
});

const o = parseArgs(process.argv.slice(2));
fs.rmSync(o.out, { recursive: true, force: true });
fs.mkdirSync(o.out, { recursive: true });
const paced = /--pace/.test(await helpText(o.gairl));
const serveArgs = ['serve', '--port', '0', ...(o.config ? [o.config] : []), '--set', `seed=${o.seed}`,
  ...(o.config ? [] : ['--set', `env=${o.task}`]), '--out', path.relative(root, path.join(o.out, 'serve')),
  ...(paced && o.minutes ? ['--minutes', String(o.minutes)] : []), ...o.extra];
if (!paced) console.error('bench-live: this gairl serve has no session pace: training runs at the frame rate (long)');
const child = spawn(o.gairl, serveArgs, { cwd: root, stdio: ['ignore', 'pipe', 'pipe'] });
const serveLog = fs.createWriteStream(path.join(o.out, 'serve.log'));
child.stdout.pipe(serveLog);
child.stderr.pipe(serveLog);
const url = await new Promise((resolve, reject) => {
  let text = '';
  child.stdout.on('data', (d) => { text += d; const m = text.match(/open (http:\/\/\S+)/); if (m) resolve(m[1]); });
  child.on('exit', (code) => reject(new Error(`gairl serve exited (${code}) before listening; see ${o.out}/serve.log`)));
});

const browser = await chromium.launch({ executablePath: process.env.CHROMIUM || '/usr/bin/chromium', headless: true, args: ['--no-sandbox'] });
const page = await (await browser.newContext({ viewport: { width: 1280, height: 720 } })).newPage();
const pageErrors = [];
page.on('pageerror', (e) => pageErrors.push(String(e)));
await page.goto(url);
await page.waitForFunction(() => window.gairlPage.state, null, { timeout: 30000 });
await page.keyboard.press('Enter');  // the person has read the guide
if (await page.evaluate(() => window.gairlPage.state.status === 'waiting')) {
  if (o.minutes) await page.fill('#minutes', String(o.minutes));
  await page.click('#btn-start');
}

const t0 = Date.now();
const deadline = t0 + 60e3 * (o.deadline ?? ((o.minutes ?? 10) * 1.5 + 10));
const over = async () => Date.now() > deadline ||
  await page.evaluate(() => ['finished', 'error', 'stopped'].includes(window.gairlPage.state && window.gairlPage.state.status));
// The shown frame rate: frames painted per 5 s window (unpaused) against the requested rate.
const fpsWindows = [];
const sampler = (async () => {
  let last = await page.evaluate(() => ({ n: window.gairlPage.framesDrawn, t: performance.now() }));
  while (!(await over())) {
    await sleep(5000);
    const now = await page.evaluate(() => ({ n: window.gairlPage.framesDrawn, t: performance.now(),
      fps: window.gairlPage.state.fps, paused: window.gairlPage.state.paused, status: window.gairlPage.state.status }));
    if (!now.paused && now.status === 'training') fpsWindows.push({ shown: (now.n - last.n) / ((now.t - last.t) / 1000), requested: now.fps });
    last = now;
  }
})();
const person = new ScriptedPerson(page, { seed: o.seed, task: o.task });
if (o.person === 'active') await person.run(over); else while (!(await over())) await sleep(1000);
await sampler;

const got = await page.evaluate(() => ({ state: window.gairlPage.state, log: window.gairlPage.log,
  metrics: window.gairlPage.metrics, presses: window.gairlPage.presses.map((p) => p.acked - p.sent),
  errors: window.gairlPage.errors }));
await browser.close();
if (child.exitCode === null && child.signalCode === null) {
  const exited = new Promise((r) => child.once('exit', r));
  child.kill('SIGINT');
  await exited;
}

const r = got.state.result || {};
const demoLine = got.log.find((l) => / demonstrations \(.*\), return /.test(l));
const demos = r.demos_return ?? (demoLine ? Number(demoLine.match(/, return (-?[\d.]+)/)[1]) : null);
const shown = quantile(fpsWindows.map((w) => w.shown), 0.5);
const result = {
  task: o.task, seed: o.seed, person: o.person, minutes: o.minutes, paced, status: got.state.status,
  wall_s: (Date.now() - t0) / 1000, final_return: r.return ?? null, final_std: r.return_std ?? null,
  demos_return: demos, optimum: r.optimum ?? null, last_eval: got.metrics.eval ?? null,
  presses: got.presses.length, mistakes: person.log.filter((p) => p.mistaken).length,
  refused: got.errors.length, ack_ms_median: quantile(got.presses, 0.5), ack_ms_p99: quantile(got.presses, 0.99),
  fps_requested: fpsWindows.length ? fpsWindows[fpsWindows.length - 1].requested : got.state.fps,
  fps_shown_median: shown, fps_shown_min: fpsWindows.length ? Math.min(...fpsWindows.map((w) => w.shown)) : null,
  page_errors: pageErrors, run_dir: r.run_dir ?? null, kept: r.kept ?? null,
};
fs.writeFileSync(path.join(o.out, 'result.json'), JSON.stringify({ ...result, person_log: person.log }, null, 1) + '\n');
const f = (v, d = 1) => (v === null || v === undefined ? '—' : Number(v).toFixed(d));
console.log(`${o.task} seed ${o.seed} ${o.person.padEnd(6)} ${result.status}: final ${f(result.final_return)} ± ${f(result.final_std)}` +
  ` (demos ${f(demos)}), ${result.presses} presses (${result.mistakes} mistaken), ack ${f(result.ack_ms_median, 0)}/${f(result.ack_ms_p99, 0)} ms` +
  ` median/p99, shown ${f(shown)} of ${result.fps_requested} fps, ${f(result.wall_s / 60)} min` +
  (result.kept && result.kept.policy === 'best' ? `; kept the best (step ${result.kept.env_steps}), the last ${f(result.kept.last.mean)}` : ''));
process.exit(result.status === 'finished' ? 0 : 1);
