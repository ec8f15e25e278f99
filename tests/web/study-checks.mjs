// Checks of study-e2e.mjs that need no browser: the store's records, and isolation — participant
// A's token on every /api/ route of `gairl study` never reads or changes participant B.
import fs from 'node:fs';
import path from 'node:path';

// OUT/study.jsonl's records (the header line left out).
export function storeRecords(dir) {
  const lines = fs.readFileSync(path.join(dir, 'study.jsonl'), 'utf8').split('\n').filter((l) => l);
  return lines.slice(1).map((l) => JSON.parse(l));
}

// The presses a feedback log holds (gairl serve's web log format: a header line, then a record
// a press — control records left out); 0 when the file is missing.
export function loggedPresses(file) {
  if (!fs.existsSync(file)) return 0;
  const records = fs.readFileSync(file, 'utf8').split('\n').filter((l) => l).slice(1).map((l) => JSON.parse(l));
  return new Set(records.filter((r) => !r.control && r.press !== undefined).map((r) => r.press)).size;
}
// A participant's live step folder (contract of #21: OUT/sessions/a<ARRIVAL>/<STEP>), the
// arrival counted from the store.
export function stepFolder(dir, id, step) {
  const arrival = storeRecords(dir).filter((r) => r.record === 'arrival').findIndex((r) => r.participant === id);
  return path.join(dir, 'sessions', `a${arrival}`, step);
}
// The presses logged in a live step's folder: presses.jsonl (practice) or each run's
// feedback-web.jsonl (session).
export function stepPresses(dir, id, step) {
  const f = stepFolder(dir, id, step);
  if (!fs.existsSync(f)) return 0;
  let n = loggedPresses(path.join(f, 'presses.jsonl'));
  for (const run of fs.readdirSync(f).filter((d) => d.startsWith('run-')))
    n += loggedPresses(path.join(f, run, 'feedback-web.jsonl'));
  return n;
}

// Every route the study serves under /api/ (docs/study.md "HTTP"), with a body that would act if
// the token's participant were at the right step.
const routes = [
  ['GET', '/api/me'], ['POST', '/api/consent', { agree: true }], ['POST', '/api/done', { step: 'train' }],
  ['POST', '/api/answers', { step: 'survey', answers: { effort: 1, keys: 'Goal / Fail' } }],
  ['POST', '/api/live/join', { step: 'train' }], ['GET', '/api/live/state'], ['GET', '/api/live/events'],
  ['POST', '/api/live/feedback', { value: 1, step_id: 1, client_time: 0, shown_time: 0 }],
  ['POST', '/api/live/control', { action: 'pause' }],
  ['GET', '/api/admin/dashboard'], ['GET', '/api/admin/download'],
];

// One request; the event stream is read for at most 1.5 s.
async function call(base, method, route, token, body) {
  const ctl = new AbortController();
  const timer = setTimeout(() => ctl.abort(), 1500);
  const headers = token ? { Authorization: 'Bearer ' + token } : {};
  if (body) headers['Content-Type'] = 'application/json';
  let status = 0, text = '';
  try {
    const r = await fetch(base + route.slice(1), { method, headers, body: body && JSON.stringify(body), signal: ctl.signal });
    status = r.status;
    const reader = r.body.getReader();
    for (;;) {
      const { done, value } = await reader.read();
      if (done) break;
      text += Buffer.from(value).toString();
    }
  } catch { /* the stream's time is up */ }
  clearTimeout(timer);
  return { status, text };
}

// A's token on every route: never B's id, token or session folder in an answer, B's state and
// B's records unchanged, the admin routes 401; no token or a made-up one: 401 on every
// participant route.
// `live`: the server has the live routes (an older one answers 404 there).
export async function checkIsolation(check, base, tokenA, tokenB, idB, storeDir, live) {
  const meB = async () => { const j = JSON.parse((await call(base, 'GET', '/api/me', tokenB)).text); delete j.live; return JSON.stringify(j); };
  const before = await meB();
  const recordsB = storeRecords(storeDir).filter((r) => r.participant === idB).length;
  const leaks = [], refused = [];
  for (const [method, route, body] of routes) {
    const r = await call(base, method, route, tokenA, body);
    const folderB = path.relative(storeDir, stepFolder(storeDir, idB, '')) + '/';
    if (r.text.includes(`"${idB}"`) || r.text.includes(tokenB) || r.text.includes(folderB)) leaks.push(`${method} ${route}`);
    if (route.startsWith('/api/admin/') && r.status !== 401) refused.push(`${method} ${route} → ${r.status}`);
    for (const t of ['', 'x'.repeat(32)]) {
      if (route.startsWith('/api/admin/') || (!live && route.startsWith('/api/live/'))) continue;
      const n = await call(base, method, route, t, body);
      if (n.status !== 401) refused.push(`${method} ${route} with ${t ? 'a made-up' : 'no'} token → ${n.status}`);
    }
  }
  check(leaks.length === 0, `isolation: no answer to A's token names B, B's token or B's session (${leaks.join(', ')})`);
  check(refused.length === 0, `isolation: admin routes refuse A's token, every participant route a missing or made-up one (${refused.join(', ')})`);
  check(await meB() === before, 'isolation: B\'s state is unchanged by A\'s requests');
  check(storeRecords(storeDir).filter((r) => r.participant === idB).length === recordsB, 'isolation: no record for B from A\'s requests');
}
