// End-to-end test of `gairl serve` in a real browser: Debian's chromium driven by playwright-core.
// Starts a training session on a tiny CartPole config, opens the page, checks that frames arrive
// and the canvas changes, presses every feedback key and checks the server's durable web log
// holds the right values credited to steps the page was shown, pauses and resumes, checks the
// reconnect message when the server goes away, and saves one screenshot per task. Also the page
// parts of #20: the first-visit guide (shown once, dismissed with Enter), the progress bars
// (advancing under session pace), readable metrics and log, and the end screen with the result.
//   node tests/web/e2e.mjs GAIRL_BINARY OUT_DIR
import { spawn } from 'node:child_process';
import { createRequire } from 'node:module';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { checkContract } from './page-contract.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
const root = path.resolve(here, '../..');
const require = createRequire(path.join(root, 'web', 'package.json'));
const { chromium } = require('playwright-core');

const [gairl, outArg] = process.argv.slice(2);
if (!gairl || !outArg) {
  console.error('usage: node tests/web/e2e.mjs GAIRL_BINARY OUT_DIR');
  process.exit(2);
}
const out = path.resolve(outArg);
fs.rmSync(out, { recursive: true, force: true });
fs.mkdirSync(path.join(out, 'screenshots'), { recursive: true });
const chromiumPath = process.env.CHROMIUM || '/usr/bin/chromium';

let failures = 0;
function check(ok, what) {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
  if (!ok) failures++;
}
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

// Starts `gairl serve ARGS --port 0` and resolves with the printed address.
function serve(args, name) {
  const child = spawn(gairl, ['serve', '--port', '0', ...args], { cwd: root, stdio: ['ignore', 'pipe', 'pipe'] });
  const logFile = fs.createWriteStream(path.join(out, `${name}.log`));
  child.stdout.pipe(logFile);
  child.stderr.pipe(logFile);
  return new Promise((resolve, reject) => {
    let text = '';
    const timer = setTimeout(() => reject(new Error(`${name}: no address printed in 60 s`)), 60000);
    child.stdout.on('data', (d) => {
      text += d;
      const m = text.match(/open (http:\/\/\S+)/);
      if (m) { clearTimeout(timer); resolve({ child, url: m[1] }); }
    });
    child.on('exit', (code) => { clearTimeout(timer); reject(new Error(`${name}: gairl serve exited (${code}) before listening; see ${name}.log`)); });
  });
}
function stop(child) {
  return new Promise((resolve) => {
    if (child.exitCode !== null) return resolve(child.exitCode);
    const t = setTimeout(() => child.kill('SIGKILL'), 15000);
    child.once('exit', (code, sig) => { clearTimeout(t); resolve(code ?? sig); });
    child.kill('SIGINT');
  });
}
async function waitFor(page, fn, arg, ms, what) {
  try {
    await page.waitForFunction(fn, arg, { timeout: ms, polling: 50 });
    return true;
  } catch {
    check(false, `${what} (within ${ms} ms)`);
    return false;
  }
}
const canvasHash = (page) => page.evaluate(() => {
  const d = document.getElementById('scene').toDataURL();
  let h = 0;
  for (let i = 0; i < d.length; i += 7) h = (h * 31 + d.charCodeAt(i)) | 0;
  return h;
});

const browser = await chromium.launch({ executablePath: chromiumPath, headless: true, args: ['--no-sandbox'] });
// 1280×720: the size the page is laid out for (nothing essential below the fold).
const context = await browser.newContext({ viewport: { width: 1280, height: 720 } });
// A backend with session pace (#20) takes --pace: lockstep keeps the checks below to the frame
// rate; one short session-paced run checks the progress bars.
const paced = /--pace/.test(await new Promise((resolve) => {
  const c = spawn(gairl, ['serve', '--help']);
  let t = '';
  c.stdout.on('data', (d) => { t += d; });
  c.on('exit', () => resolve(t));
}));
const lockstep = paced ? ['--pace', 'display'] : [];
const tiny = ['--set', 'gail.total_steps=2000', '--set', 'part2.total_steps=2000', '--set', 'eval.final_episodes=5',
  '--set', 'eval.curve_freq=1000000', '--set', 'gail.g_steps=1', '--set', 'gail.trpo.timesteps_per_batch=256'];
const t0 = Date.now();
try {
  // ---------- training: frames, keys, the durable log ----------
  const serveDir = path.join(out, 'serve');
  // Relative (gairl serve runs in the repository root), so no machine's path shows in the page.
  const { child, url } = await serve(['--fps', '60', '--out', path.relative(root, serveDir), ...lockstep, ...tiny],
    'train');
  const page = await context.newPage();
  const consoleErrors = [];
  page.on('pageerror', (e) => consoleErrors.push(String(e)));
  page.on('console', (m) => { if (m.type() === 'error') consoleErrors.push(m.text()); });
  await page.goto(url);
  // The first visit shows the guide; keys give no feedback while it is open; Enter closes it.
  check(await page.isVisible('#intro'), 'the first visit shows the guide');
  check((await page.textContent('#intro-goal')).includes('pole'), 'the guide names the goal of the task');
  await page.keyboard.press('ArrowUp');
  await sleep(300);
  check(await page.evaluate(() => window.gairlPage.presses.length === 0), 'no feedback while the guide is open');
  await page.keyboard.press('Enter');
  check(!(await page.isVisible('#intro')), 'Enter dismisses the guide');
  await waitFor(page, () => window.gairlPage.framesDrawn >= 20, null, 30000, 'frames arrive and are drawn');
  check(await page.evaluate(() => window.gairlPage.connected), 'the event stream is connected');
  const h1 = await canvasHash(page);
  await sleep(700);
  const h2 = await canvasHash(page);
  check(h1 !== h2, 'the canvas changes from frame to frame');
  check((await page.textContent('#env')) === 'CartPole-v1', 'the page names the task');
  check((await page.textContent('#phase')).includes('Part 1'), 'the phase indicator shows Part 1');

  const presses = [['ArrowUp', 1], ['w', 1], ['ArrowDown', -1], ['s', -1], ['g', 2], ['f', -2]];
  for (let i = 0; i < presses.length; i++) {
    const [key, value] = presses[i];
    await page.keyboard.press(key);
    const flashed = await page.evaluate(() => document.getElementById('flash').textContent);
    await waitFor(page, (n) => window.gairlPage.presses.length >= n, i + 1, 5000, `key ${key} is acknowledged`);
    check(flashed === (value > 0 ? '+' : '−') + Math.abs(value), `key ${key} flashes ${flashed}`);
    await sleep(150);
  }
  await page.click('#btn-good');
  await waitFor(page, () => window.gairlPage.presses.length >= 7, null, 5000, 'the Good button is acknowledged');
  const pageState = await page.evaluate(() => ({ presses: window.gairlPage.presses, received: window.gairlPage.received, errors: window.gairlPage.errors }));
  check(pageState.errors.length === 0, `no refused press (${JSON.stringify(pageState.errors)})`);
  check((await page.textContent('#c-presses')) === '7', 'the page counts 7 presses');
  check((await page.textContent('#c-goal')) === '1' && (await page.textContent('#c-fail')) === '1', 'goal and fail counted once each');

  // The web log is durable at acknowledgement: read it now, while the run goes on.
  const lines = fs.readFileSync(path.join(serveDir, 'run-0', 'feedback-web.jsonl'), 'utf8').trim().split('\n');
  const header = JSON.parse(lines[0]);
  check(header.format === 'gairl-feedback-log' && header.env === 'CartPole-v1' && header.scale === 2, 'the web log has its header');
  // A press is one record (its credited steps in `credit`: [episode, first step, [weights]]);
  // control records (speed, pause, resume) hold no feedback.
  const events = [];
  for (const record of lines.slice(1).map((l) => JSON.parse(l))) {
    if (record.control) continue;
    if (!record.credit) { events.push(record); continue; }
    for (const [episode, first, weights] of record.credit)
      weights.forEach((weight, k) => events.push({ ...record, episode, step: first + k, weight }));
  }
  const byPress = new Map();
  for (const e of events) { if (!byPress.has(e.press)) byPress.set(e.press, []); byPress.get(e.press).push(e); }
  const expected = [...presses.map((p) => p[1]), 1];
  check(byPress.size === expected.length, `the log holds ${expected.length} presses (got ${byPress.size})`);
  const received = new Set(pageState.received);
  const first = pageState.received[0].split(':').map(Number);
  [...byPress.keys()].sort((a, b) => a - b).forEach((k, i) => {
    const evs = byPress.get(k);
    const ack = pageState.presses[i];
    check(evs.every((e) => e.value === expected[i] && e.source === 'person'), `press ${k}: value ${expected[i]} in every piece`);
    const total = evs.reduce((s, e) => s + e.weight, 0);
    check(Math.abs(total - 1) < 1e-9, `press ${k}: weights sum to 1 over ${evs.length} steps`);
    // Deep TAMER spreads a press over the steps shown 0.2–4 s before it: the ones this page
    // received, or (for the first presses) ones the server showed before the page connected —
    // never a step after the one on screen when the press arrived.
    const before = (e, f) => e.episode < f[0] || (e.episode === f[0] && e.step < f[1]);
    const ra = ack ? [ack.received_at.episode, ack.received_at.step + 1] : [0, 0];
    check(evs.every((e) => (received.has(`${e.episode}:${e.step}`) || before(e, first)) && before(e, ra)),
      `press ${k}: credited only to shown steps, none after the step on screen`);
    check(ack && ack.press === k && ack.credited.length === evs.length, `press ${k}: the answer names the same steps`);
  });

  // The metrics: the shown step's GAIRL reward, then H's loss (after it learnt from the presses)
  // and D's accuracies (after a discriminator round, every 256 steps here).
  await waitFor(page, () => { const m = window.gairlPage.metrics; return m && m.hrn_loss != null && m.accuracy != null; },
    null, 15000, 'H\'s loss and D\'s accuracies arrive');
  const shown = await page.evaluate(() => ({ g: document.getElementById('m-gairl').textContent,
    h: document.getElementById('m-hrn').textContent, a: document.getElementById('m-acc').textContent }));
  check(Number.isFinite(Number(shown.g)), `the GAIRL reward of the step is shown (${shown.g})`);
  check(/^\d+(\.\d{1,4})?( after \d+ updates)?$/.test(shown.h), `the HRN loss is shown, rounded (${shown.h})`);
  check(/expert [01]\.\d\d · generator [01]\.\d\d/.test(shown.a), `D's accuracies are shown (${shown.a})`);

  // Pause with space: the frames stop; space again resumes.
  await page.keyboard.press(' ');
  await waitFor(page, () => window.gairlPage.state && window.gairlPage.state.paused, null, 5000, 'space pauses');
  await sleep(300);
  const f1 = await page.evaluate(() => window.gairlPage.framesDrawn);
  await sleep(800);
  const f2 = await page.evaluate(() => window.gairlPage.framesDrawn);
  check(f1 === f2, `no frame while paused (${f1} → ${f2})`);
  check(await page.isVisible('#paused-overlay'), 'the page says it is paused');
  await page.keyboard.press(' ');
  await waitFor(page, (n) => window.gairlPage.framesDrawn > n + 5, f2, 5000, 'space resumes');

  // Speed slider: 30 fps is taken by the server.
  await page.evaluate(() => { const s = document.getElementById('fps'); s.value = 30; s.dispatchEvent(new Event('change')); });
  await waitFor(page, () => window.gairlPage.state && window.gairlPage.state.fps === 30, null, 5000, 'the speed slider sets 30 fps');
  await waitFor(page, () => window.gairlPage.log.some((l) => /^speed 60 → 30 fps/.test(l)), null, 5000, 'the log says the speed changed');
  check(await page.evaluate(() => window.gairlPage.log.some((l) => /^paused/.test(l)) && window.gairlPage.log.some((l) => /^resumed/.test(l))),
    'the log says paused and resumed');
  const longDecimals = await page.evaluate(() => [...document.querySelectorAll('aside b, #log, header, .progress')]
    .map((e) => e.textContent).filter((t) => /\d\.\d{5}/.test(t) || /\{"/.test(t)));
  check(longDecimals.length === 0, `no long decimals or raw JSON on the page (${longDecimals.join(' | ')})`);
  const below = await page.evaluate(() => [...document.querySelectorAll('#canvas-wrap, #keys, aside .panel, .progress')]
    .filter((e) => e.getBoundingClientRect().bottom > window.innerHeight + 1).map((e) => e.id || e.className));
  check(below.length === 0, `nothing essential below the fold at 1280×720 (${below.join(', ')})`);

  // A second watcher sees the same run, the counts included.
  const other = await context.newPage();
  await other.goto(url);
  await waitFor(other, () => window.gairlPage.framesDrawn >= 5, null, 10000, 'a second watcher gets frames');
  check(!(await other.isVisible('#intro')), 'the guide is not shown again in the same browser');
  check((await other.textContent('#c-presses')) === '7', 'the second watcher sees the counts');
  await other.close();

  await page.screenshot({ path: path.join(out, 'screenshots', 'CartPole-v1.png') });
  check(consoleErrors.length === 0, `no error in the page's console (${consoleErrors.join(' | ')})`);

  // Without the token the page says what to do.
  const bare = await context.newPage();
  await bare.goto(url.replace(/\?token=.*/, ''));
  check((await bare.textContent('#banner')).includes('token'), 'a page without token explains it');
  await bare.close();

  // The server goes away: the page says so.
  const code = await stop(child);
  check(code === 0, `gairl serve stops cleanly on SIGINT (exit ${code})`);
  await waitFor(page, () => !document.getElementById('banner').classList.contains('hidden'), null, 5000, 'the connection-lost banner shows');
  check((await page.textContent('#banner')).includes('reconnecting'), 'the banner says it reconnects');
  await page.close();

  // ---------- the page against the backend contract of #20 (a stub server) ----------
  await checkContract(context, check, root, path.join(out, 'contract.png'));

  // ---------- the end screen: a tiny run at full frame rate, to its result ----------
  {
    const s = await serve(['--fps', '1000', '--out', path.relative(root, path.join(out, 'serve-end')), ...lockstep,
      '--set', 'gail.total_steps=600', '--set', 'part2.total_steps=600', '--set', 'eval.final_episodes=5',
      '--set', 'eval.curve_freq=1000000', '--set', 'gail.g_steps=1', '--set', 'gail.trpo.timesteps_per_batch=200'], 'end');
    const p = await context.newPage();
    await p.goto(s.url);
    await p.keyboard.press('Enter');  // another port, another origin: the guide shows again
    if (await waitFor(p, () => !document.getElementById('end-card').classList.contains('hidden'), null, 30000, 'the end screen appears')) {
      const r = await p.evaluate(() => ({ ret: document.getElementById('r-return').textContent,
        replay: document.getElementById('r-replay').textContent, policy: document.getElementById('r-policy').textContent }));
      check(/^\d+(,\d{3})*\.\d ± \d+(,\d{3})*\.\d/.test(r.ret), `the end screen gives the final evaluation (${r.ret})`);
      const arg = r.replay.replace(/^gairl serve --replay /, '');
      check(arg !== r.replay && fs.existsSync(path.resolve(root, arg)), `the end screen gives a replay command that names a folder (${r.replay})`);
      check(fs.existsSync(path.resolve(root, r.policy)), `the end screen names the saved policy (${r.policy})`);
      await p.screenshot({ path: path.join(out, 'screenshots', 'end.png') });
    }
    await p.close();
    check((await stop(s.child)) === 0, 'the finished session stops cleanly');
  }

  // ---------- session pace (when the backend has it): the progress bars advance ----------
  if (paced) {
    // --wait-start: nothing trains until the page's Start, which sends the minutes chosen.
    const s = await serve(['--minutes', '3', '--wait-start', '--out', path.relative(root, path.join(out, 'serve-paced')), ...tiny], 'paced');
    const p = await context.newPage();
    await p.goto(s.url);
    await p.keyboard.press('Enter');  // another origin: the guide shows again
    await waitFor(p, () => !document.getElementById('start-box').classList.contains('hidden'), null, 15000,
      '--wait-start: the page offers Start while the session waits');
    await sleep(500);
    check(await p.evaluate(() => window.gairlPage.progress === null && window.gairlPage.framesDrawn === 0),
      '--wait-start: nothing trains or shows before Start');
    await p.fill('#minutes', '1');
    await p.click('#btn-start');
    await waitFor(p, () => window.gairlPage.state.status === 'training' && window.gairlPage.state.minutes === 1, null, 10000,
      '--wait-start: Start begins a 1-minute session');
    await waitFor(p, () => window.gairlPage.progress && window.gairlPage.progress.parts, null, 15000, 'session pace: progress arrives');
    const at = await p.evaluate(() => window.gairlPage.progress.parts.map((q) => q.steps).reduce((a, b) => a + b, 0));
    await waitFor(p, (n) => window.gairlPage.progress.parts.map((q) => q.steps).reduce((a, b) => a + b, 0) > n, at, 10000,
      'session pace: the progress advances');
    const bar = await p.evaluate(() => document.querySelector('#pp-1 .txt').textContent);
    check(/steps/.test(bar), `session pace: the Part 1 bar reads its steps (${bar})`);
    await p.close();
    check((await stop(s.child)) === 0, 'session pace: gairl serve stops cleanly');
  } else {
    console.log('skip session pace (this gairl serve has no --pace): the progress bars read "—"');
  }


  // ---------- one screenshot per task (random actions, no training) ----------
  for (const env of ['MountainCar-v0', 'LunarLander-v2', 'InvertedDoublePendulum-v4', 'Hopper-v4', 'HalfCheetah-v4']) {
    const s = await serve(['--watch', env, '--fps', '60', '--seed', '3'], env);
    const p = await context.newPage();
    await p.goto(s.url);
    const ok = await waitFor(p, () => window.gairlPage.framesDrawn >= 25, null, 20000, `${env}: frames are drawn`);
    if (ok) {
      const shapes = await p.evaluate(() => window.gairlPage.frame.scene.shapes.length);
      check(shapes >= 3, `${env}: the scene has ${shapes} shapes`);
      await p.screenshot({ path: path.join(out, 'screenshots', `${env}.png`) });
    }
    await p.close();
    check((await stop(s.child)) === 0, `${env}: gairl serve --watch stops cleanly`);
  }
} catch (e) {
  check(false, String(e && e.stack || e));
} finally {
  await browser.close();
}
console.log(`${failures === 0 ? 'PASS' : 'FAILED'}: browser test, ${failures} failure(s), ${((Date.now() - t0) / 1000).toFixed(1)} s; screenshots in ${path.join(out, 'screenshots')}`);
process.exit(failures === 0 ? 0 : 1);
