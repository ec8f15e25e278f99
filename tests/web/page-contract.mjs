// The page against the #20 backend contract (progress, part notes, H's prediction and agreement,
// the learner's evaluation, credited steps, part-tagged metrics, the waiting state's Start, the
// end screen's result), served by a stub: a small node HTTP server that serves web/ and an event
// stream of hand-written messages, so the page's handling of every field is checked whether or
// not the real backend sends it yet. Called by e2e.mjs: await checkContract(context, check, root,
// screenshot path or null).
import http from 'node:http';
import fs from 'node:fs';
import path from 'node:path';

const files = { '/': 'index.html', '/app.js': 'app.js', '/scene.js': 'scene.js', '/style.css': 'style.css' };
const types = { html: 'text/html', js: 'text/javascript', css: 'text/css' };
const scene = { view: [-2.4, 2.4, -0.8, 2.4], background: [1, 1, 1, 1],
  shapes: [{ kind: 'polygon', label: 'cart', points: [[-0.2, -0.12], [0.2, -0.12], [0.2, 0.12], [-0.2, 0.12]], fill: [0, 0, 0, 1] }] };
const status = (over) => ({ env: 'CartPole-v1', mode: 'train', status: 'training', run_dir: 'runs/x/run-0', paused: false,
  fps: 15, phase: 'part2', alpha: 1, watchers: 1, keys: { goal: 2, good: 1, bad: -1, fail: -2 }, pace: 'session', minutes: 10,
  part1_share: 0.4, feedback: { presses: 12, goal: 1, good: 6, bad: 4, fail: 1, credited_steps: 1234 },
  metrics: { hrn_loss: 0.01234567, h_updates: 40, part: 2, accuracy: { expert: 0.491234567, generator: 0.1312345, part: 1 },
    eval: { part: 2, return: 187.25, episodes: 10, env_steps: 45000 }, h_agree: { share: 0.8, presses: 20 } },
  progress: { part: 2, paused: false, session_seconds: 600, session_seconds_left: 312.4, learner_steps_per_s: 180.2,
    parts: [{ part: 1, steps: 30720, budget: 30720, seconds_left: 0 }, { part: 2, steps: 40000, budget: 80000, seconds_left: 310.7 }] },
  ...over });

// Answers a request for one of `table`'s page files (URL path → file under web/) and says
// whether it did; the study page's stub (study-live-stub.mjs) shares it.
export function stubWebFile(table, root, u, res) {
  const f = table[u.pathname];
  if (!f) return false;
  res.writeHead(200, { 'Content-Type': types[f.split('.').pop()] });
  res.end(fs.readFileSync(path.join(root, 'web', f)));
  return true;
}
// Starts an event stream's answer.
export function stubEventStream(res) {
  res.writeHead(200, { 'Content-Type': 'text/event-stream', 'Cache-Control': 'no-store' });
}

function stub(root) {
  const watchers = [], controls = [];
  const server = http.createServer((req, res) => {
    const u = new URL(req.url, 'http://x');
    if (stubWebFile(files, root, u, res)) return;
    if (u.pathname === '/api/events') {
      stubEventStream(res);
      watchers.push(res);
      return;
    }
    if (u.pathname === '/api/control' && req.method === 'POST') {
      let body = '';
      req.on('data', (d) => { body += d; });
      req.on('end', () => {
        controls.push(JSON.parse(body));
        res.writeHead(200, { 'Content-Type': 'application/json' });
        res.end(JSON.stringify({ ok: true, state: status({ status: 'training' }) }));
      });
      return;
    }
    res.writeHead(404);
    res.end();
  });
  const send = (event, data) => { for (const w of watchers) w.write(`event: ${event}\ndata: ${JSON.stringify(data)}\n\n`); };
  return new Promise((resolve) => server.listen(0, '127.0.0.1', () =>
    resolve({ url: `http://127.0.0.1:${server.address().port}/?token=t`, send, controls, watchers,
      close: () => { for (const w of watchers) w.end(); server.close(); } })));
}

export async function checkContract(context, check, root, shot) {
  const s = await stub(root);
  const page = await context.newPage();
  const text = (id) => page.textContent('#' + id);
  try {
    await page.goto(s.url);
    await page.keyboard.press('Enter');  // the first-visit guide (a new origin)
    for (let i = 0; i < 50 && !s.watchers.length; i++) await new Promise((r) => setTimeout(r, 100));
    s.send('state', { ...status({}), episodes: [], log: ['part 1: 30720 env steps, D\'s accuracies {"expert":0.4912345678,"generator":0.131234567}'] });
    s.send('frame', { id: 7, episode: 1000000003, display_episode: 3, step: 41, phase: 'part2', part: 2, alpha: 1, return: 41, gairl_reward: 0.61234, h: 0.4234567, scene });
    s.send('part', { part: 2, title: 'Part 2: a new agent', text: 'It starts from scratch on c_gail + α·H.' });
    await page.waitForFunction(() => window.gairlPage.framesDrawn >= 1 && window.gairlPage.parts.length >= 1, null, { timeout: 5000 });
    check((await text('pp-2')).includes('40,000 / 80,000 steps · 5:11 left'), `contract: Part 2's bar (${await text('pp-2')})`);
    check((await text('pp-1')).includes('done'), `contract: Part 1's bar says done (${await text('pp-1')})`);
    const width = await page.evaluate(() => document.querySelector('#pp-2 .fill').style.width);
    check(/^50(\.0)?%$/.test(width), `contract: Part 2's bar is half full (${width})`);
    check((await text('session-left')) === 'session 5:12 left', `contract: the session's time left (${await text('session-left')})`);
    check((await text('m-eval')) === '187.3' && (await text('eval-part')) === 'Part 2 · 10 ep',
      `contract: the latest evaluation (${await text('m-eval')}, ${await text('eval-part')})`);
    check((await text('ep-step')) === '3 · 41', `contract: the display's own episode number (${await text('ep-step')})`);
    check((await text('m-h')) === '+0.423', `contract: H's prediction for the shown step (${await text('m-h')})`);
    check((await text('m-agree')) === '80 % of 20', `contract: H's agreement (${await text('m-agree')})`);
    check((await text('c-events')) === '1,234' && (await text('c-presses')) === '12', 'contract: presses and credited steps');
    check((await text('acc-part')) === "Part 1's last" && (await text('hrn-part')) === 'Part 2', 'contract: metrics name their part');
    check((await text('m-hrn')) === '0.0123 after 40 updates', `contract: H's loss rounded (${await text('m-hrn')})`);
    check(await page.isVisible('#part-card') && (await text('part-title')) === 'Part 2: a new agent', 'contract: the part note shows');
    check((await text('log')).includes('expert 0.491, generator 0.131'), `contract: the log in words (${await text('log')})`);

    // A Python environment's render() frame (scene.image, a PNG): drawn over the view box.
    const png = 'iVBORw0KGgoAAAANSUhEUgAAAAIAAAABCAIAAAB7QOjdAAAAD0lEQVR4nGN4JiIiskADAAfDAetWR9D6AAAAAElFTkSuQmCC';
    const drawn = await page.evaluate(() => window.gairlPage.framesDrawn);
    s.send('frame', { id: 8, episode: 1000000003, display_episode: 3, step: 42, phase: 'part2', part: 2, alpha: 1, return: 42,
      scene: { view: [0, 2, 0, 1], background: [1, 1, 1, 1], shapes: [], image: { width: 2, height: 1, png } } });
    await page.waitForFunction((n) => window.gairlPage.framesDrawn > n, drawn, { timeout: 5000 });
    const pixels = await page.evaluate(() => {
      const c = document.getElementById('scene'), s = Math.min(c.width / 2, c.height);
      const ox = (c.width - 2 * s) / 2, oy = (c.height - s) / 2, g = c.getContext('2d');
      const at = (x) => Array.from(g.getImageData(Math.floor(ox + x * s), Math.floor(oy + s / 2), 1, 1).data.slice(0, 3));
      return [at(0.5), at(1.5)];
    });
    check(JSON.stringify(pixels) === '[[230,20,20],[20,160,40]]', `contract: a render() frame's pixels (${JSON.stringify(pixels)})`);

    if (shot) await page.screenshot({ path: shot });
    s.send('status', status({ status: 'waiting' }));
    await page.waitForSelector('#start-box:not(.hidden)', { timeout: 5000 });
    check((await page.inputValue('#minutes')) === '10', `contract: the minutes field starts at the session's (${await page.inputValue('#minutes')})`);
    await page.fill('#minutes', '7');
    await page.click('#btn-start');
    await page.waitForSelector('#start-box.hidden', { state: 'attached', timeout: 5000 });
    check(JSON.stringify(s.controls) === '[{"action":"start","minutes":7}]', `contract: Start posts the minutes (${JSON.stringify(s.controls)})`);

    s.send('status', status({ status: 'finished', result: { return: 498.123, return_std: 3.456, episodes: 100, demos_return: 271.2,
      optimum: 500, policy_dir: 'runs/x/run-0/policies/gairl', replay_command: 'gairl serve --replay runs/x/run-0/policies/gairl', run_dir: 'runs/x/run-0',
      kept: { policy: 'best', env_steps: 85720, curve_return: 500, last: { episodes: 100, mean: 203.34, std: 8 } } } }));
    await page.waitForSelector('#end-card:not(.hidden)', { timeout: 5000 });
    check((await text('r-return')) === '498.1 ± 3.5 over 100 episodes' && (await text('r-demos')) === '271.2' && (await text('r-optimum')) === '500',
      `contract: the end screen (${await text('r-return')}, ${await text('r-demos')}, ${await text('r-optimum')})`);
    check((await text('r-kept')) === 'the best of Part 2 (500.0 at step 85,720); the last: 203.3 ± 8.0',
      `contract: the kept policy (${await text('r-kept')})`);
    check((await text('r-replay')) === 'gairl serve --replay runs/x/run-0/policies/gairl', 'contract: the end screen\'s replay command');
  } catch (e) {
    check(false, 'contract: ' + String(e && e.stack || e));
  } finally {
    await page.close();
    s.close();
  }
}
