// The study page's live steps against the contract of issue #21 (docs/study.md "HTTP"), served
// by a stub: a small node server with the study page at /, the live page at /live/ and the
// participant routes /api/me, /api/live/join and /api/live/{events,feedback,control}, scripted
// through queued → running → done, so the page's side (Start, the queue, the live page under
// /live/ with the participant's ?t= token, back and on when done, a reload mid-step) is checked
// whether or not the real backend runs live steps yet. Called by study-e2e.mjs:
//   await checkStudyLive(browser, check, root, screenshot path or null)
import http from 'node:http';
import { stubEventStream, stubWebFile } from './page-contract.mjs';

const files = {
  '/': 'study.html', '/study.js': 'study.js', '/study.css': 'study.css',
  '/live/': 'index.html', '/live/app.js': 'app.js', '/live/scene.js': 'scene.js', '/live/style.css': 'style.css',
};
const TOKEN = 'tok-stub-1';
const steps = [
  { id: 'practice', type: 'practice', env: 'CartPole-v1', seconds: 5 },
  { id: 'questions', type: 'questionnaire', items: [{ id: 'q', kind: 'text', label: 'Q', required: false, max_chars: 10 }] },
];
const scene = { view: [-2.4, 2.4, -0.8, 2.4], background: [1, 1, 1, 1],
  shapes: [{ kind: 'polygon', label: 'cart', points: [[-0.2, -0.12], [0.2, -0.12], [0.2, 0.12], [-0.2, 0.12]], fill: [0, 0, 0, 1] }] };
const liveStatus = { env: 'CartPole-v1', mode: 'watch', status: 'training', run_dir: 'sessions/a0/practice', paused: false,
  fps: 15, phase: 'watch', alpha: 1, watchers: 1, keys: { goal: 2, good: 1, bad: -1, fail: -2 },
  feedback: { presses: 0, goal: 0, good: 0, bad: 0, fail: 0 } };

function stub(root) {
  const st = { position: 0, live: null, joins: [], requests: [], feedback: [], watchers: [], events: [] };
  const me = () => ({ participant: 'P1', study: 'stub', steps: steps.length, position: st.position,
    declined: false, completed: false, step: steps[st.position], live: st.live });
  const json = (res, code, body) => { res.writeHead(code, { 'Content-Type': 'application/json' }); res.end(JSON.stringify(body)); };
  const server = http.createServer((req, res) => {
    const u = new URL(req.url, 'http://x');
    if (stubWebFile(files, root, u, res)) return;
    const auth = req.headers.authorization === 'Bearer ' + TOKEN || u.searchParams.get('t') === TOKEN;
    st.requests.push({ method: req.method, path: u.pathname, query: u.search, auth });
    if (!auth) return json(res, 401, { error: 'token required' });
    if (u.pathname === '/api/live/events') {
      stubEventStream(res);
      st.events.push(u.search);
      st.watchers.push(res);
      req.on('close', () => { st.watchers = st.watchers.filter((w) => w !== res); });
      return;
    }
    let body = '';
    req.on('data', (d) => { body += d; });
    req.on('end', () => {
      if (u.pathname === '/api/me' && req.method === 'GET') return json(res, 200, me());
      if (u.pathname === '/api/live/join' && req.method === 'POST') {
        st.joins.push(JSON.parse(body));
        if (!st.live) st.live = { step: 'practice', mode: 'practice', status: 'queued', position: 2, queued: 2 };
        return json(res, 200, st.live);
      }
      if (u.pathname === '/api/live/feedback' && req.method === 'POST') {
        st.feedback.push(JSON.parse(body));
        return json(res, 200, { ok: true, press: st.feedback.length, credited: [], received_at: { episode: 0, step: 0 },
          counts: { ...liveStatus.feedback, presses: st.feedback.length, good: st.feedback.length } });
      }
      return json(res, 404, { error: 'no such route' });
    });
  });
  const send = (event, data) => { for (const w of st.watchers) w.write(`event: ${event}\ndata: ${JSON.stringify(data)}\n\n`); };
  return new Promise((resolve) => server.listen(0, '127.0.0.1', () => resolve({
    st, send, url: `http://127.0.0.1:${server.address().port}/?t=${TOKEN}`,
    close: () => { for (const w of st.watchers) w.end(); server.close(); } })));
}

const until = async (fn, ms) => {
  for (const end = Date.now() + ms; Date.now() < end; await new Promise((r) => setTimeout(r, 50))) if (await fn()) return true;
  return false;
};

export async function checkStudyLive(browser, check, root, shot) {
  const s = await stub(root);
  const context = await browser.newContext({ viewport: { width: 1280, height: 900 } });
  const page = await context.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(String(e)));
  try {
    await page.goto(s.url);
    await page.waitForSelector('#step button', { timeout: 5000 });
    check((await page.textContent('#step button')) === 'Start', 'live stub: a practice step offers Start');
    await page.click('#step button');
    check(await until(() => s.st.joins.length === 1, 5000) && s.st.joins[0].step === 'practice',
      `live stub: Start posts /api/live/join {"step": "practice"} (${JSON.stringify(s.st.joins)})`);
    await page.waitForSelector('#queue', { timeout: 5000 });
    check((await page.textContent('#queue')).includes('number 2 of 2'), `live stub: the waiting page shows the queue position (${await page.textContent('#queue')})`);
    s.st.live = { ...s.st.live, position: 1, queued: 1 };
    check(await until(async () => (await page.textContent('#queue')).includes('number 1 of 1'), 4000), 'live stub: the queue position follows /api/me');
    s.st.live = { step: 'practice', mode: 'practice', status: 'running' };
    await page.waitForURL((u) => u.pathname === '/live/', { timeout: 5000 });
    const at = new URL(page.url());
    check(at.search === '?t=' + TOKEN, `live stub: the live view is the page /live/?t=TOKEN (${at.pathname}${at.search})`);
    check(await until(() => s.st.events.length === 1, 5000) && s.st.events[0] === '?t=' + TOKEN,
      `live stub: the live page's event stream is /api/live/events?t=TOKEN (${JSON.stringify(s.st.events)})`);
    s.send('state', { ...liveStatus, episodes: [], log: [] });
    s.send('frame', { id: 5, episode: 0, step: 3, phase: 'watch', alpha: 1, return: 3, scene });
    await page.waitForFunction(() => window.gairlPage && window.gairlPage.framesDrawn >= 1, null, { timeout: 5000 });
    check(await page.evaluate(() => window.gairlPage.api) === '/api/live', 'live stub: under /live/ the page talks to /api/live');
    await page.keyboard.press('Enter');  // the first-visit guide
    await page.keyboard.press('ArrowUp');
    check(await until(() => s.st.feedback.length === 1, 5000) && s.st.feedback[0].step_id === 5 && s.st.feedback[0].value === 1,
      `live stub: a key in the practice round (watch mode) posts /api/live/feedback with the shown frame (${JSON.stringify(s.st.feedback)})`);
    const fb = s.st.requests.find((r) => r.path === '/api/live/feedback');
    check(fb && fb.auth, 'live stub: the press carries the participant\'s token');
    check(!s.st.requests.some((r) => r.path.startsWith('/api/') && !r.path.startsWith('/api/live/') && r.path !== '/api/me'),
      'live stub: the live view calls no route of gairl serve\'s (/api/events, /api/feedback …)');
    if (shot) await page.screenshot({ path: shot });

    // A reload mid-step (of the live page, or of the study page's address) returns to the live
    // view without joining again.
    await page.reload();
    const reloaded = await until(() => s.st.events.length === 2, 5000);
    await page.goto(s.url);
    await page.waitForURL((u) => u.pathname === '/live/', { timeout: 5000 });
    check(reloaded && await until(() => s.st.events.length === 3, 5000) && s.st.joins.length === 1,
      `live stub: a reload mid-step comes back to the live view (streams ${s.st.events.length}, joins ${s.st.joins.length})`);

    // The server records the step done: the live page goes back to the study page, which moves on.
    s.st.position = 1;
    s.st.live = { step: 'practice', mode: 'practice', status: 'ended', end: 'done' };
    await page.waitForURL((u) => u.pathname === '/', { timeout: 5000 });
    check(await until(async () => (await page.$('fieldset[data-item="q"]')) !== null, 5000) && new URL(page.url()).search === '?t=' + TOKEN,
      'live stub: when /api/me moves on, the live page returns to the study page at the next step');
    check(errors.length === 0, `live stub: no error in the page (${errors.join(' | ')})`);
  } catch (e) {
    check(false, 'live stub: ' + String(e && e.stack || e));
  } finally {
    await context.close();
    s.close();
  }
}
