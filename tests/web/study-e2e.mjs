// End-to-end test of `gairl study` in a real browser (Debian's chromium, playwright-core), on a
// tiny study written into OUT_DIR: three participants at once, each in their own browser
// context, through consent → instructions → practice → a short training session with scripted
// presses → questionnaire → completion code; one declines, one reloads mid-session and goes on.
// Then the dashboard (admin token) lists all three with their step and condition; every /api/
// route refuses participant A's token for B's data; the store holds exactly the acknowledged
// records; and a SIGKILL mid-study with a restart on the same --out loses nothing acknowledged,
// every participant continuing where they were. The live steps (practice, session) run the live
// page when the server has them (GET /api/me sends "live"); an older server records them with
// Continue, and the page's live side is checked against a stub (study-live-stub.mjs).
//   node tests/web/study-e2e.mjs GAIRL_BINARY OUT_DIR
import { execFileSync, spawn } from 'node:child_process';
import { createRequire } from 'node:module';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { checkStudyLive } from './study-live-stub.mjs';
import { checkIsolation, stepFolder, stepPresses, storeRecords } from './study-checks.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
const root = path.resolve(here, '../..');
const require = createRequire(path.join(root, 'web', 'package.json'));
const { chromium } = require('playwright-core');

const [gairl, outArg] = process.argv.slice(2);
if (!gairl || !outArg) {
  console.error('usage: node tests/web/study-e2e.mjs GAIRL_BINARY OUT_DIR');
  process.exit(2);
}
const out = path.resolve(outArg);
fs.rmSync(out, { recursive: true, force: true });
fs.mkdirSync(path.join(out, 'screenshots'), { recursive: true });

let failures = 0;
function check(ok, what) {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
  if (!ok) failures++;
}
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

// The study: practice of 6 s, a 0.2-minute session on a tiny budget, two conditions.
const CODE = 'E2E-DONE-7';
const studyDir = path.join(out, 'study');
fs.mkdirSync(studyDir);
fs.writeFileSync(path.join(studyDir, 'consent.md'), 'CONSENT TEXT: you may stop at any time.\n');
fs.writeFileSync(path.join(studyDir, 'instructions.md'), 'INSTRUCTIONS: Up is good, Down is bad.\n');
// Steps and items as inline tables, one a line (TOML: the same as [[steps]] tables).
const budget = ['gail.total_steps=600', 'part2.total_steps=600', 'eval.final_episodes=2', 'eval.curve_freq=1000000',
  'gail.g_steps=1', 'gail.trpo.timesteps_per_batch=200'];
fs.writeFileSync(path.join(studyDir, 'study.toml'), [
  'name = "browser"', 'seed = 5', 'participant_param = "PID"', 'max_concurrent = 2', 'steps = [',
  '  { type = "consent", text_file = "consent.md" },',
  '  { type = "instructions", text_file = "instructions.md" },',
  '  { type = "practice", seconds = 6 },',
  `  { type = "session", id = "train", minutes = 0.2, fps = 30, set = ${JSON.stringify(budget)} },`,
  '  { type = "questionnaire", id = "survey", items = [',
  '    { id = "effort", kind = "likert", label = "Effort", points = 5 },',
  '    { id = "keys", kind = "choice", label = "Keys used most", options = ["Good / Bad", "Goal / Fail"] },',
  '    { id = "notes", kind = "text", label = "Notes", required = false, max_chars = 200 } ] },',
  `  { type = "completion", code = "${CODE}" } ]`,
  'conditions = [ { name = "a" }, { name = "b", set = ["alpha=0.5"] } ]', ''].join('\n'));

// Starts `gairl study` on --out DIR (a free port); resolves with the base address and the
// admin dashboard's.
function study(dir, name) {
  const child = spawn(gairl, ['study', path.relative(root, path.join(studyDir, 'study.toml')), '--port', '0',
    '--out', path.relative(root, dir)], { cwd: root, stdio: ['ignore', 'pipe', 'pipe'] });
  const log = fs.createWriteStream(path.join(out, `${name}.log`));
  child.stdout.pipe(log);
  child.stderr.pipe(log);
  return new Promise((resolve, reject) => {
    let text = '';
    const timer = setTimeout(() => reject(new Error(`${name}: no address printed in 30 s`)), 30000);
    child.stdout.on('data', (d) => {
      text += d;
      const link = text.match(/participants' link: (http:\/\/[^/\s]+\/)/), dash = text.match(/dashboard \(admin\): (\S+)/);
      if (link && dash) { clearTimeout(timer); resolve({ child, base: link[1], dashboard: dash[1] }); }
    });
    child.on('exit', (code) => { clearTimeout(timer); reject(new Error(`${name}: gairl study exited (${code}); see ${name}.log`)); });
  });
}
function stop(child, signal = 'SIGINT') {
  return new Promise((resolve) => {
    if (child.exitCode !== null) return resolve(child.exitCode);
    const t = setTimeout(() => child.kill('SIGKILL'), 15000);
    child.once('exit', (code, sig) => { clearTimeout(t); resolve(code ?? sig); });
    child.kill(signal);
  });
}
const getJson = async (url) => (await fetch(url)).json();

// One participant's browser: the page, what the server acknowledged (POSTs answered 200).
async function participant(browser, base, id) {
  const context = await browser.newContext({ viewport: { width: 1280, height: 900 } });
  const page = await context.newPage();
  // marks: where each live step's answers begin in `acked`
  const who = { id, context, page, acked: [], errors: [], marks: {} };
  page.on('pageerror', (e) => who.errors.push(String(e)));
  page.on('response', async (r) => {
    const u = new URL(r.url());
    if (r.request().method() === 'POST' && r.ok() && u.pathname.startsWith('/api/'))
      who.acked.push({ path: u.pathname, body: JSON.parse(r.request().postData() || '{}') });
  });
  await page.goto(`${base}?PID=${id}`);
  await page.waitForFunction(() => /[?&]t=/.test(location.search), null, { timeout: 10000 });
  who.token = new URL(page.url()).searchParams.get('t');
  return who;
}
const stepButton = (who, label) => who.page.click(`#step button:text-is("${label}")`, { timeout: 10000 });
async function atStep(who, pattern, ms = 10000) {
  try {
    await who.page.waitForFunction((p) => location.pathname === '/' && document.getElementById('step') &&
      new RegExp(p).test(document.getElementById('progress').textContent + ' ' + document.getElementById('step').textContent),
    pattern, { timeout: ms, polling: 100 });
    return true;
  } catch { check(false, `${who.id}: reaches ${pattern} (within ${ms} ms)`); return false; }
}
// The live page (it replaces the study page during a live step), once it has the session's state.
async function livePage(who) {
  await who.page.waitForURL((u) => u.pathname === '/live/', { timeout: 60000 });
  await who.page.waitForFunction(() => window.gairlPage && window.gairlPage.state, null, { timeout: 20000 });
  return who.page;
}

// The presses the server acknowledged to `who` in their live step `kind` (its latest round).
function acknowledgedPresses(who, kind) {
  const end = kind === 'practice' && who.marks.session > who.marks.practice ? who.marks.session : undefined;
  return who.acked.slice(who.marks[kind], end).filter((x) => x.path === '/api/live/feedback').length;
}

// A live step (practice or session) in the live view: Start/Join, then presses once frames show;
// returns when the page has moved on. Without live steps on the server: Continue.
async function liveStep(who, kind, opts = {}) {
  const label = await who.page.textContent('#step button');
  if (label === 'Continue') {  // a server without live steps
    if (opts.reload) {
      await who.page.reload();
      await who.page.waitForSelector('#step button');
      check(/training session/.test(await who.page.textContent('#step')), `${who.id}: a reload mid-session shows the same step`);
    }
    await stepButton(who, 'Continue');
    return 'continue';
  }
  who.marks[kind] = who.acked.length;
  await stepButton(who, kind === 'practice' ? 'Start' : 'Join');
  try {
    await liveSteps(who, kind, opts);
  } catch (e) {  // a practice round is short: on a slow machine it may end before its presses
    if (kind !== 'practice' || new URL(who.page.url()).pathname === '/live/') throw e;
    console.log(`     (${who.id}: the practice round ended after ${acknowledgedPresses(who, 'practice')} presses)`);
  }
  return 'live';
}
async function liveSteps(who, kind, opts) {
  const lp = await livePage(who);
  const prepare = async () => {
    if (await lp.isVisible('#btn-intro-ok')) await lp.click('#btn-intro-ok');
    if (await lp.isVisible('#btn-start')) await lp.click('#btn-start');  // --wait-start
    await lp.waitForFunction(() => window.gairlPage.framesDrawn >= 3, null, { timeout: 20000 });
  };
  // n presses, each acknowledged before the next.
  const press = async (n) => {
    for (let i = 0; i < n; i++) {
      await lp.press('body', i % 2 ? 'ArrowDown' : 'ArrowUp');  // the keys, as a person
      await lp.waitForFunction((k) => window.gairlPage.presses.length >= k, i + 1, { timeout: 5000 });
    }
  };
  await prepare();
  await press(opts.presses ?? 2);
  if (opts.shot) await who.page.screenshot({ path: path.join(out, 'screenshots', opts.shot) });
  if (opts.reload) {
    await who.page.reload();
    await livePage(who);
    const counted = await lp.textContent('#c-presses');
    check(counted === '2', `${who.id}: after a reload mid-session the live view is back, its 2 presses counted (${counted})`);
    await prepare().catch(() => {});
    await press(1);
  }
}

// Through the whole study; `reload` reloads mid-session.
async function walk(who, reload) {
  await atStep(who, 'CONSENT TEXT');
  await stepButton(who, 'I agree');
  await atStep(who, 'INSTRUCTIONS');
  await stepButton(who, 'Continue');
  await atStep(who, 'practice round');
  who.mode = await liveStep(who, 'practice');
  await atStep(who, 'training session', 30000);
  await liveStep(who, 'session', { reload, shot: reload ? undefined : 'study-session.png' });
  if (!await atStep(who, 'Effort', 60000)) return;
  await who.page.check('input[name="effort"][value="4"]');
  await who.page.check('input[name="keys"][value="Good / Bad"]');
  await who.page.fill('textarea[name="notes"]', `notes of ${who.id}`);
  await stepButton(who, 'Submit');
  await atStep(who, CODE);
}

// What the store holds of `who` as "consent:…", "step:…", "answers:…" lines, and what the server
// acknowledged to their page in the same words (live steps the server ends itself have no POST).
const recorded = (r) => r.record === 'consent' ? `consent:${r.agree}` : r.record === 'answers'
  ? `answers:${r.step}:${JSON.stringify(r.answers)}` : `step:${r.step}`;
const acknowledged = (who) => who.acked.filter((x) => ['/api/consent', '/api/done', '/api/answers'].includes(x.path))
  .map((x) => x.path === '/api/consent' ? `consent:${x.body.agree}` : x.path === '/api/answers'
    ? `answers:${x.body.step}:${JSON.stringify(x.body.answers)}` : `step:${x.body.step}`);
function storeOf(dir, who) {
  const acked = acknowledged(who);
  return storeRecords(dir).filter((r) => r.participant === who.id && r.record !== 'arrival').map(recorded)
    .filter((d) => acked.includes(d) || !(who.mode === 'live' && ['step:practice', 'step:train'].includes(d)));
}

// Two participants, KA in the training session (in its live view with a press acknowledged, on
// a server with live steps) and KB just acknowledged their answers, when the server is
// SIGKILLed; restarted on the same --out (another port), each reopens their address (same t=)
// and is where they were, with every acknowledged record and press on disk; KA joins again.
async function killRestart() {
  const dir = path.join(out, 'out-restart');
  let s = await study(dir, 'study-kill');
  const [ka, kb] = await Promise.all(['KA', 'KB'].map((id) => participant(browser, s.base, id)));
  const upTo = async (who, untilSession) => {
    await atStep(who, 'CONSENT TEXT'); await stepButton(who, 'I agree');
    await atStep(who, 'INSTRUCTIONS'); await stepButton(who, 'Continue');
    await atStep(who, 'practice round');
    who.mode = await liveStep(who, 'practice', { presses: 0 });
    await atStep(who, 'training session', 30000);
    if (untilSession) return;
    await liveStep(who, 'session');
    await atStep(who, 'Effort', 60000);
    await who.page.check('input[name="effort"][value="2"]');
    await who.page.check('input[name="keys"][value="Goal / Fail"]');
    await stepButton(who, 'Submit');
    await who.page.waitForFunction(() => document.querySelector('.code'), null, { timeout: 10000 });
  };
  await Promise.all([upTo(ka, true), upTo(kb, false)]);
  if (ka.mode === 'live') await liveStep(ka, 'session', { presses: 1 });  // KA mid-session, a press acknowledged
  check((await stop(s.child, 'SIGKILL')) === 'SIGKILL', 'gairl study is killed (SIGKILL) mid-study');
  if (ka.mode === 'live')
    check(stepPresses(dir, 'KA', 'train') === acknowledgedPresses(ka, 'session') && acknowledgedPresses(ka, 'session') === 1,
      `kill: KA's acknowledged press of the session cut short is logged (${stepPresses(dir, 'KA', 'train')})`);
  // Where each was: one step on per consent given, step done and questionnaire answered.
  const position = (who) => storeRecords(dir).filter((r) => r.participant === who.id && r.record !== 'arrival').length;
  const before = { KA: storeOf(dir, ka), KB: storeOf(dir, kb) };
  for (const who of [ka, kb])
    check(JSON.stringify(before[who.id]) === JSON.stringify(acknowledged(who)),
      `kill: ${who.id}'s acknowledged records are all in the store (${before[who.id].join(', ')})`);
  s = await study(dir, 'study-restart');
  try {
    for (const who of [ka, kb]) await who.page.goto(`${s.base}?t=${who.token}`);
    await atStep(kb, CODE);
    check((await kb.page.textContent('.code')) === CODE, 'restart: KB continues at the completion code');
    const me = await getJson(`${s.base}api/me?t=${ka.token}`);
    check(me.step && me.position === position(ka) && me.position >= 2,
      `restart: KA continues where they were (step ${me.step && me.step.id}, position ${me.position} of the store's ${position(ka)})`);
    await atStep(ka, 'training session', 30000);
    if (ka.mode === 'live') {  // the session cut by the kill starts again with Join
      await stepButton(ka, 'Join');
      await livePage(ka);
      await ka.page.waitForSelector('#start-box:not(.hidden)', { timeout: 10000 }).catch(() => {});
      check(await ka.page.isVisible('#start-box') && (await ka.page.textContent('#env')) === 'CartPole-v1',
        'restart: KA joins the session again: its live view waits for Start');
    }
    const dash = await getJson(s.dashboard);
    const steps = Object.fromEntries(dash.participants.map((p) => [p.participant, p.step]));
    check(steps.KA === 'train' && steps.KB === 'completion', `restart: the dashboard has KA at the session, KB done (${JSON.stringify(steps)})`);
    for (const who of [ka, kb])
      check(JSON.stringify(storeOf(dir, who)) === JSON.stringify(acknowledged(who)),
        `restart: ${who.id}'s store holds exactly the acknowledged records (${storeOf(dir, who).join(', ')})`);
  } finally {
    check((await stop(s.child)) === 0, 'the restarted gairl study stops cleanly');
    for (const who of [ka, kb]) await who.context.close();
  }
}

const t0 = Date.now();
const browser = await chromium.launch({ executablePath: process.env.CHROMIUM || '/usr/bin/chromium', headless: true,
  args: ['--no-sandbox'] });
let server = null;
try {
  // ---------- the page's live side against the contract (a stub server) ----------
  await checkStudyLive(browser, check, root, null);

  // ---------- three participants at once on the real server ----------
  const storeDir = path.join(out, 'out');
  server = await study(storeDir, 'study');
  const [a, b, c] = await Promise.all(['PA', 'PB', 'PC'].map((id) => participant(browser, server.base, id)));
  await Promise.all([
    walk(a, false),
    walk(b, true),
    (async () => { await atStep(c, 'CONSENT TEXT'); await stepButton(c, 'I do not agree'); await atStep(c, 'did not agree'); })(),
  ]);
  console.log(`     (live steps: ${a.mode === 'live' ? 'the live page' : 'this server has none; recorded with Continue'})`);
  for (const who of [a, b]) {
    check((await who.page.textContent('.code')) === CODE, `${who.id}: the completion code is shown`);
    check(who.errors.length === 0, `${who.id}: no error in the page (${who.errors.join(' | ')})`);
  }
  await a.page.screenshot({ path: path.join(out, 'screenshots', 'study-completion.png') });
  const c1 = await getJson(`${server.base}api/me?t=${c.token}`);
  check(c1.declined === true && !c1.step, 'PC: declined, no step shown');

  // The dashboard: all three, their step and condition, the conditions balanced.
  const dash = await getJson(server.dashboard);
  const row = Object.fromEntries(dash.participants.map((p) => [p.participant, p]));
  check(dash.participants.length === 3 && row.PA && row.PB && row.PC, `the dashboard lists the three participants (${dash.participants.map((p) => p.participant)})`);
  check(row.PA.step === 'completion' && row.PA.completed && row.PB.step === 'completion' && row.PB.completed,
    `the dashboard: PA and PB completed (${row.PA.step}, ${row.PB.step})`);
  check(row.PC.consent === 'declined' && row.PC.condition === '' && !row.PC.completed, 'the dashboard: PC declined, unassigned');
  check(new Set([row.PA.condition, row.PB.condition]).size === 2 && ['a', 'b'].includes(row.PA.condition),
    `the dashboard: PA and PB in the two conditions (${row.PA.condition}, ${row.PB.condition})`);
  if (a.mode === 'live')
    for (const [who, r] of [[a, row.PA], [b, row.PB]]) {
      const n = acknowledgedPresses(who, 'practice') + acknowledgedPresses(who, 'session');
      check(r.presses === n, `the dashboard: ${who.id}'s presses are the ${n} acknowledged (${r.presses})`);
    }

  // Isolation: A's token on every route never reaches B.
  await checkIsolation(check, server.base, a.token, b.token, 'PB', storeDir, a.mode === 'live');

  // The store: exactly the acknowledged consents, steps and answers, nothing of PC but the decline.
  const records = storeRecords(storeDir);
  for (const who of [a, b, c])
    check(JSON.stringify(storeOf(storeDir, who)) === JSON.stringify(acknowledged(who)),
      `${who.id}: the store holds exactly the acknowledged records (${storeOf(storeDir, who).join(', ')})`);
  check(records.filter((r) => r.participant === 'PC').length === 2, 'PC: the store holds only the arrival and the decline');
  if (a.mode === 'live') {
    for (const who of [a, b])
      for (const [step, kind] of [['practice', 'practice'], ['train', 'session']])
        check(stepPresses(storeDir, who.id, step) === acknowledgedPresses(who, kind),
          `${who.id}: the ${step} folder logs exactly the ${acknowledgedPresses(who, kind)} acknowledged presses (${stepPresses(storeDir, who.id, step)})`);
  }
  check((await stop(server.child)) === 0, 'gairl study stops cleanly on SIGINT');
  server = null;
  if (a.mode === 'live') {
    // `gairl study export` (its study file from the store, as started from root): each session's
    // dataset holds exactly the acknowledged presses.
    const dataset = path.join(out, 'export');
    execFileSync(gairl, ['study', 'export', path.relative(root, storeDir), '--out', path.relative(root, dataset)],
      { cwd: root, stdio: ['ignore', 'pipe', 'pipe'] });
    for (const who of [a, b]) {
      const arrival = path.basename(path.dirname(stepFolder(storeDir, who.id, 'train')));
      const meta = JSON.parse(fs.readFileSync(path.join(dataset, `${arrival}-train`, 'data', 'metadata.json'), 'utf8'));
      const exported = new Set(meta.gairl.presses.map((p) => `${p.run}/${p.press}`)).size;
      check(exported === acknowledgedPresses(who, 'session'),
        `${who.id}: the export's session dataset holds exactly the ${acknowledgedPresses(who, 'session')} acknowledged presses (${exported})`);
    }
  }

  for (const who of [a, b, c]) await who.context.close();

  // ---------- SIGKILL mid-study, restart on the same --out ----------
  await killRestart();
} catch (e) {
  check(false, String(e && e.stack || e));
} finally {
  if (server) await stop(server.child);
  await browser.close();
}
console.log(`${failures === 0 ? 'PASS' : 'FAILED'}: study browser test, ${failures} failure(s), ${((Date.now() - t0) / 1000).toFixed(1)} s`);
process.exit(failures === 0 ? 0 : 1);
