// The live page's logic: the event stream (frames, episodes, feedback, progress, status), the
// feedback keys and buttons, the controls, the parts' progress, what H makes of the presses, the
// learning curve, the readable log, the first-visit guide, the part notes, the end screen and the
// reconnect message. Fields an older backend (or `--pace display`) does not send read "—".
// window.gairlPage exposes the page's state for the browser tests and the scripted person.
'use strict';

(function () {
  const $ = (id) => document.getElementById(id);
  const F = window.GairlFormat;
  // Served by `gairl serve` at /: its API at /api/…, the token in ?token=. Served by `gairl study`
  // at /live/ (a participant's practice or session step, docs/study.md): the participant's own
  // live session at /api/live/…, their token in ?t=; the study fixes the session's length.
  const live = location.pathname.startsWith('/live/');
  const api = live ? '/api/live' : '/api';
  const token = new URLSearchParams(location.search).get(live ? 't' : 'token') || '';
  const page = {
    framesDrawn: 0,       // frames painted
    frame: null,          // the frame on screen
    shownAt: 0,           // s, performance clock, when it was painted
    presses: [],          // server answers to this page's presses: {..., kind, step_id, sent, acked} (ms)
    errors: [],           // failed presses or controls
    state: null,          // the last status
    episodes: [],         // {episode, phase, return, length}
    received: [],         // "episode:step" of the latest frames received (the test checks credit)
    metrics: {},          // the last metrics: hrn_loss, h_updates, accuracy, gairl_reward, eval, h_agree
    progress: null,       // the last progress event
    parts: [],            // the `part` events received
    log: [],              // the log lines as shown
    connected: false,
    introOpen: false,
    api,                  // the API base: /api or /api/live
  };
  window.gairlPage = page;

  const canvas = $('scene'), ctx = canvas.getContext('2d');
  const curve = $('curve'), cctx = curve.getContext('2d');
  let pending = null;     // the newest frame received, not yet painted
  let framesReceived = 0; // frames received so far (a decoded picture paints only if newest)
  let scale = 2;          // value of N (from the status)
  let paused = false, mode = 'train';
  let shownPart;          // 1 or 2: the part of the step on screen

  function headers() {
    return { 'Content-Type': 'application/json', Authorization: 'Bearer ' + token };
  }
  function message(text) { $('message').textContent = text || ''; }
  const partOf = (phase) => ({ part1: 1, part2: 2 })[phase];

  // ---- canvas sizing: the drawing follows the window, at the display's pixel density ----
  function fit(c, cssHeightFromWidth) {
    const r = c.getBoundingClientRect();
    const dpr = window.devicePixelRatio || 1;
    const w = Math.max(1, Math.round(r.width * dpr));
    const h = Math.max(1, Math.round((cssHeightFromWidth ? r.width * cssHeightFromWidth : r.height) * dpr));
    if (c.width !== w || c.height !== h) { c.width = w; c.height = h; return true; }
    return false;
  }
  window.addEventListener('resize', () => {
    if (fit(canvas) && page.frame) GairlScene.drawScene(ctx, page.frame.scene, canvas.width, canvas.height);
    if (fit(curve, 130 / 420)) drawCurve();
  });

  function paint() {
    if (pending) {
      const f = pending;
      pending = null;
      fit(canvas);
      GairlScene.drawScene(ctx, f.scene, canvas.width, canvas.height);
      page.frame = f;
      page.shownAt = performance.now() / 1000;
      page.framesDrawn++;
      // The display's own episode number (session pace numbers its steps' episodes apart from the
      // learner's); an older backend sends only `episode`.
      const ep = f.display_episode ?? f.episode;
      $('ep-step').textContent = `${F.num(ep)} · ${F.num(f.step)}`;
      $('ret').textContent = F.num(f.return ?? 0, 1);
      $('alpha').textContent = F.sig(f.alpha);
      $('m-h').textContent = F.signed(f.h);
      if (f.gairl_reward != null) $('m-gairl').textContent = F.signed(f.gairl_reward);
      if (f.phase) setPhase(f.phase);
    }
    requestAnimationFrame(paint);
  }
  requestAnimationFrame(paint);

  function setPhase(p) {
    const names = { part1: 'Part 1 · GAIL + feedback', part2: 'Part 2 · GAIRL', replay: 'replay', watch: 'watch (random actions)' };
    $('phase').textContent = names[p] || p;
    const n = partOf(p);
    $('agent-part').textContent = n === 1 ? 'Part 1 · GAIL generator' : n === 2 ? 'Part 2 · new agent' : p;
    if (n !== shownPart) { shownPart = n; partTags(); }
  }
  // Each metric names the part it comes from: D trains in Part 1 only, so in Part 2 its
  // accuracies are Part 1's last; H's loss is from the part it was reported in.
  function partTags() {
    const m = page.metrics;
    const hp = m.hrn_part ?? m.part ?? (m.hrn_loss == null ? undefined : shownPart);
    $('hrn-part').textContent = hp ? 'Part ' + hp : '—';
    const ap = (m.accuracy && m.accuracy.part) || 1;
    $('acc-part').textContent = shownPart === 2 && ap === 1 ? "Part 1's last" : 'Part ' + ap;
  }


  // ---- learning curve: true return per episode, its running mean, and the episode's summed
  // GAIRL reward (what the agent optimises) on its own axis at the right ----
  function drawCurve() {
    fit(curve, 130 / 420);
    const w = curve.width, h = curve.height, eps = page.episodes;
    cctx.clearRect(0, 0, w, h);
    cctx.fillStyle = '#fafbfc';
    cctx.fillRect(0, 0, w, h);
    if (!eps.length) {
      cctx.fillStyle = '#9aa3b0';
      cctx.font = `${Math.round(12 * (window.devicePixelRatio || 1))}px system-ui`;
      cctx.fillText('no finished episode yet', 10, h / 2);
      return;
    }
    const rets = eps.map((e) => e.return);
    let lo = Math.min(0, ...rets), hi = Math.max(1, ...rets);
    const pad = 28 * (window.devicePixelRatio || 1);
    const X = (i) => pad + (eps.length === 1 ? 0.5 : i / (eps.length - 1)) * (w - pad - 6);
    const Y = (v) => h - 14 - ((v - lo) / (hi - lo)) * (h - 24);
    cctx.strokeStyle = '#d5d9df';
    cctx.beginPath(); cctx.moveTo(pad, Y(lo)); cctx.lineTo(w, Y(lo)); cctx.stroke();
    cctx.fillStyle = '#6b7380';
    cctx.font = `${Math.round(10 * (window.devicePixelRatio || 1))}px system-ui`;
    cctx.fillText(hi.toFixed(0), 2, Y(hi) + 8);
    cctx.fillText(lo.toFixed(0), 2, Y(lo));
    eps.forEach((e, i) => {
      cctx.fillStyle = e.phase === 'part1' ? '#9aa6ba' : '#3866c9';
      cctx.beginPath(); cctx.arc(X(i), Y(e.return), 2.5, 0, 2 * Math.PI); cctx.fill();
    });
    cctx.strokeStyle = '#e08a1e';
    cctx.lineWidth = 2;
    cctx.beginPath();
    let sum = 0;
    eps.forEach((e, i) => {
      sum += e.return;
      if (i >= 10) sum -= eps[i - 10].return;
      const m = sum / Math.min(i + 1, 10);
      if (i === 0) cctx.moveTo(X(i), Y(m)); else cctx.lineTo(X(i), Y(m));
    });
    cctx.stroke();
    const g = eps.filter((e) => e.gairl_return != null);
    if (g.length) {
      const gv = g.map((e) => e.gairl_return);
      let glo = Math.min(...gv), ghi = Math.max(...gv);
      if (ghi - glo < 1e-9) { glo -= 1; ghi += 1; }
      const GY = (v) => h - 14 - ((v - glo) / (ghi - glo)) * (h - 24);
      cctx.strokeStyle = '#2a9d5b';
      cctx.lineWidth = 1.5;
      cctx.beginPath();
      let first = true;
      eps.forEach((e, i) => {
        if (e.gairl_return == null) return;
        if (first) { cctx.moveTo(X(i), GY(e.gairl_return)); first = false; } else cctx.lineTo(X(i), GY(e.gairl_return));
      });
      cctx.stroke();
      cctx.fillStyle = '#2a9d5b';
      cctx.textAlign = 'right';
      cctx.fillText(ghi.toFixed(0), w - 2, GY(ghi) + 8);
      cctx.fillText(glo.toFixed(0), w - 2, GY(glo));
      cctx.textAlign = 'left';
    }
    cctx.lineWidth = 1;
  }


  // ---- status from the server ----
  function applyStatus(s) {
    const prev = page.state;
    // A control's answer can arrive after a later status from the event stream: keep the later.
    if (prev && s.rev !== undefined && prev.rev !== undefined && s.rev < prev.rev) return;
    page.state = s;
    mode = s.mode;
    $('env').textContent = s.env;
    $('status').textContent = s.status;
    $('status').title = s.run_dir || '';
    $('watchers').textContent = s.watchers;
    paused = !!s.paused;
    $('paused-overlay').classList.toggle('hidden', !paused);
    $('pause-label').textContent = paused ? 'Resume' : 'Pause';
    if (document.activeElement !== $('fps')) { $('fps').value = Math.min(60, s.fps); $('fps-value').textContent = s.fps; }
    if (s.phase) setPhase(s.phase); else if (s.mode !== 'train') setPhase(s.mode);
    if (s.keys) {
      scale = s.keys.goal;
      document.querySelector('#btn-goal .val').textContent = '+' + scale;
      document.querySelector('#btn-fail .val').textContent = '−' + scale;
      document.querySelectorAll('#intro .n').forEach((el) => { el.textContent = scale; });
    }
    // A study's practice round (watch mode, live) takes presses too: shown, nothing trains.
    const training = (live || s.mode === 'train') && s.feedback !== null;
    for (const id of ['btn-goal', 'btn-good', 'btn-bad', 'btn-fail']) $(id).disabled = !training;
    if (s.feedback) applyCounts(s.feedback);
    applyMetrics(s.metrics || {});
    if (s.progress) applyProgress(s.progress);
    $('start-box').classList.toggle('hidden', s.status !== 'waiting');
    if (s.minutes && document.activeElement !== $('minutes')) $('minutes').value = s.minutes;
    // Speed changes and pauses in the log; a backend that logs them itself (#20) is not repeated.
    if (prev && prev.run_dir === s.run_dir) {
      if (prev.fps !== s.fps) controlLog(`speed ${prev.fps} → ${s.fps} fps`);
      if (!!prev.paused !== paused) controlLog(paused ? 'paused' : 'resumed');
    }
    showResult(s);
    introGoal(s.env);
  }
  // The end screen: the final evaluation beside the demonstrations' return, the saved policy and
  // the command that replays it (--replay also takes the run folder).
  function showResult(s) {
    const r = s.result;
    const done = s.status === 'finished' && r && r.return !== undefined && s.mode === 'train';
    $('end-card').classList.toggle('hidden', !done);
    if (s.status === 'error' && r) message('run failed: ' + r.message);
    if (!done) return;
    const eps = r.episodes ? ` over ${r.episodes} episodes` : '';
    $('r-return').textContent = `${F.num(r.return, 1)} ± ${F.num(r.return_std, 1)}${eps}`;
    $('r-kept').textContent = keptText(r.kept);
    $('r-demos').textContent = F.num(r.demos_return, 1);
    $('r-optimum').textContent = F.num(r.optimum, 0);
    // An older backend names only the run folder; gairl run saves the GAIRL agent in policies/gairl.
    const policy = r.policy_dir || (r.run_dir ? r.run_dir + '/policies/gairl' : null);
    $('r-policy').textContent = policy || '—';
    $('r-replay').textContent = r.replay_command || (r.run_dir ? 'gairl serve --replay ' + r.run_dir : '—');
    message('');
  }
  // Which of Part 2's policies the session kept: its best by the greedy evaluations (session
  // pace; the last one's figure beside it) or its last.
  function keptText(k) {
    if (!k || k.policy !== 'best') return 'the last of Part 2';
    const last = k.last ? `; the last: ${F.num(k.last.mean, 1)} ± ${F.num(k.last.std, 1)}` : '';
    return `the best of Part 2 (${F.num(k.curve_return, 1)} at step ${F.num(k.env_steps)})${last}`;
  }
  // H's loss (with its update count), D's accuracies, the learner's latest greedy evaluation,
  // H's agreement with the recent presses.
  function applyMetrics(update) {
    const m = page.metrics = { ...page.metrics, ...update };  // a field left out keeps its value
    $('m-hrn').textContent = m.hrn_loss == null ? '—'
      : F.sig(m.hrn_loss) + (m.h_updates ? ` after ${F.num(m.h_updates)} updates` : '');
    $('m-acc').textContent = m.accuracy == null ? '—'
      : `expert ${F.num(m.accuracy.expert, 2)} · generator ${F.num(m.accuracy.generator, 2)}`;
    partTags();
    if (m.gairl_reward !== undefined) $('m-gairl').textContent = F.signed(m.gairl_reward);
    const e = m.eval;
    $('m-eval').textContent = !e ? '—' : F.num(e.return, 1);
    $('eval-part').textContent = !e ? '' : `Part ${e.part} · ${F.num(e.episodes)} ep`;
    $('m-eval').title = e ? `after ${F.num(e.env_steps)} learner steps` : '';
    const a = m.h_agree;
    $('m-agree').textContent = !a || !a.presses ? '—' : `${F.percent(a.share)} of ${a.presses}`;
  }
  function applyCounts(c) {
    if (!c) return;  // an answer without counts (a practice round's) changes none
    for (const k of ['presses', 'goal', 'good', 'bad', 'fail']) $('c-' + k).textContent = F.num(c[k]);
    $('c-events').textContent = F.num(c.credited_steps ?? c.events);
  }
  // A bar per part (env steps done of its budget, time left) and the session's time left.
  function applyProgress(p) {
    page.progress = p;
    for (const n of [1, 2]) {
      const q = (p.parts || []).find((x) => x.part === n);
      const el = $('pp-' + n);
      const frac = q && q.budget > 0 ? Math.min(1, q.steps / q.budget) : 0;
      el.querySelector('.fill').style.width = (100 * frac).toFixed(1) + '%';
      el.classList.toggle('now', p.part === n);
      el.querySelector('.txt').textContent = !q ? '—'
        : `${F.num(q.steps)} / ${F.num(q.budget)} steps · ${q.steps >= q.budget ? 'done' : F.duration(q.seconds_left) + ' left'}`;
    }
    $('session-left').textContent = 'session ' + (F.absent(p.session_seconds_left) ? '—'
      : F.duration(p.session_seconds_left) + ' left' + (p.paused ? ' (paused)' : ''));
    $('learner-rate').textContent = 'learner ' + (F.absent(p.learner_steps_per_s) ? '—' : F.num(p.learner_steps_per_s) + ' steps/s');
  }
  // A control's log line, from the page when the server's (sent before or after the status that
  // shows the change) is not there within 3 s either side.
  const recent = { page: new Map(), server: new Map() };
  function controlLog(line) {
    const now = performance.now();
    if (now - (recent.server.get(line) ?? -1e9) < 3000) return;
    recent.page.set(line, now);
    addLog(line);
  }
  function serverLog(line) {
    const now = performance.now();
    recent.server.set(line, now);
    if (now - (recent.page.get(line) ?? -1e9) < 3000) { recent.page.delete(line); return; }
    addLog(line);
  }
  function addLog(line) {
    const el = $('log');
    const text = F.logLine(line);
    page.log.push(text);
    el.textContent += text + '\n';
    el.scrollTop = el.scrollHeight;
  }
  // A part starts (or, on connecting, is going on): its title and text (the backend's, which also
  // logs the title) over the canvas until OK; once per part and page.
  function showPart(p) {
    if (!p || page.parts.some((q) => q.part === p.part)) return;
    page.parts.push(p);
    $('part-title').textContent = p.title || `Part ${p.part}`;
    $('part-text').textContent = p.text || '';
    $('part-card').classList.remove('hidden');
  }

  // ---- the first-visit guide: the keys, the goal, the two parts (again with "?") ----
  const goals = {
    'CartPole-v1': 'keep the pole upright and the cart on the track (an episode lasts at most 500 steps)',
    'MountainCar-v0': 'get the car up to the flag on the right; it must swing back and forth to gain speed',
    'LunarLander-v2': 'land gently on the pad between the two flags, upright, without wasting fuel',
    'InvertedDoublePendulum-v4': 'keep the two-link pole balanced upright on the cart',
    'Hopper-v4': 'hop forward without falling', 'HalfCheetah-v4': 'run forward as fast as it can',
  };
  function introGoal(env) {
    $('intro-env').textContent = env || 'the task';
    $('intro-goal').textContent = goals[env] || 'do well at its task';
  }
  const introKey = 'gairl.intro.seen';
  function intro(open) {
    page.introOpen = open;
    $('intro').classList.toggle('hidden', !open);
    if (open) $('btn-intro-ok').focus();
    else { try { localStorage.setItem(introKey, '1'); } catch { /* storage off: shown again next time */ } }
  }
  let seen = false;
  try { seen = localStorage.getItem(introKey) === '1'; } catch { /* storage off */ }
  intro(!seen);
  $('btn-intro-ok').addEventListener('click', () => intro(false));
  $('btn-help').addEventListener('click', (e) => { e.currentTarget.blur(); intro(true); });
  $('btn-part-ok').addEventListener('click', (e) => { e.currentTarget.blur(); $('part-card').classList.add('hidden'); });
  $('btn-copy').addEventListener('click', (e) => {
    e.currentTarget.blur();
    if (navigator.clipboard) navigator.clipboard.writeText($('r-replay').textContent).catch(() => {});
  });

  // ---- the event stream; EventSource reconnects by itself, the banner says so ----
  function connect() {
    if (!token) {
      $('banner').textContent = live ? 'No participant token: open the study page again from its link.'
        : 'No session token: open the address that gairl serve printed (…/?token=…).';
      $('banner').classList.remove('hidden');
      return;
    }
    const es = new EventSource(api + '/events?' + (live ? 't=' : 'token=') + encodeURIComponent(token));
    es.onopen = () => {
      page.connected = true;
      $('banner').classList.add('hidden');
      $('conn').textContent = 'connected'; $('conn').className = 'badge ok';
    };
    es.onerror = () => {
      page.connected = false;
      $('banner').textContent = 'Connection to the server lost — reconnecting…';
      $('banner').classList.remove('hidden');
      $('conn').textContent = 'disconnected'; $('conn').className = 'badge down';
    };
    const on = (name, fn) => es.addEventListener(name, (e) => fn(JSON.parse(e.data)));
    on('state', (s) => {
      page.episodes = s.episodes || [];
      $('log').textContent = '';
      page.log = [];
      page.state = null;  // a snapshot is no change: nothing to log
      (s.log || []).forEach(addLog);
      applyStatus(s);
      if (s.part && Array.isArray(s.parts)) showPart(s.parts.find((q) => q.part === s.part));
      drawCurve();
    });
    on('status', applyStatus);
    on('run', (s) => { page.episodes = []; page.state = null; page.metrics = {}; page.parts = []; drawCurve(); applyStatus(s); });
    on('frame', (f) => {
      // A frame with a picture is painted once decoded, unless a newer frame came meanwhile.
      const seq = ++framesReceived;
      if (f.scene && f.scene.image) {
        GairlScene.decodeImage(f.scene).then(() => { if (seq === framesReceived) pending = f; },
                                             (err) => message('frame not drawn: ' + err));
      } else {
        pending = f;
      }
      page.received.push(f.episode + ':' + f.step);
      if (page.received.length > 4000) page.received.splice(0, 2000);
    });
    on('episode', (ep) => { page.episodes.push(ep); drawCurve(); });
    on('feedback', (j) => applyCounts(j.counts));
    on('metrics', applyMetrics);
    on('progress', applyProgress);
    on('part', showPart);
    on('log', (j) => serverLog(j.line));
  }

  // ---- feedback ----
  function flash(kind, value) {
    const el = $('flash');
    el.className = 'flash on ' + kind;
    el.textContent = (value > 0 ? '+' : '−') + Math.abs(value);
    const btn = $('btn-' + kind);
    btn.classList.add('pressed');
    requestAnimationFrame(() => requestAnimationFrame(() => { el.classList.remove('on'); }));
    setTimeout(() => btn.classList.remove('pressed'), 150);
  }
  async function press(kind) {
    if (!live && mode !== 'train') { message('this session only shows a policy: feedback trains nothing'); return; }
    if (!page.frame) { message('no step shown yet'); return; }
    const value = { goal: scale, good: 1, bad: -1, fail: -scale }[kind];
    const body = { value, step_id: page.frame.id, client_time: performance.now() / 1000, shown_time: page.shownAt };
    flash(kind, value);
    try {
      const sent = performance.now();
      const r = await fetch(api + '/feedback', { method: 'POST', headers: headers(), body: JSON.stringify(body) });
      const j = await r.json();
      if (!r.ok) { page.errors.push(j); message(j.error || ('HTTP ' + r.status)); return; }
      page.presses.push({ ...j, kind, step_id: body.step_id, sent, acked: performance.now() });
      applyCounts(j.counts);
      message('');
    } catch (err) {
      page.errors.push({ error: String(err) });
      message('feedback not sent: ' + err);
    }
  }
  async function control(body) {
    try {
      const r = await fetch(api + '/control', { method: 'POST', headers: headers(), body: JSON.stringify(body) });
      const j = await r.json();
      if (!r.ok) { page.errors.push(j); message(j.error); return; }
      applyStatus(j.state);
    } catch (err) { message('control not sent: ' + err); }
  }

  const keymap = { ArrowUp: 'good', w: 'good', W: 'good', ArrowDown: 'bad', s: 'bad', S: 'bad',
                   g: 'goal', G: 'goal', f: 'fail', F: 'fail' };
  window.addEventListener('keydown', (e) => {
    if (e.ctrlKey || e.metaKey || e.altKey) return;
    if (page.introOpen) {  // the guide takes no feedback: Enter or Escape closes it
      if (e.key === 'Enter' || e.key === 'Escape') { e.preventDefault(); intro(false); }
      return;
    }
    if (document.activeElement === $('minutes')) return;
    if (e.key === 'Enter' && !$('part-card').classList.contains('hidden')) { $('part-card').classList.add('hidden'); return; }
    if (e.key === ' ' || e.code === 'Space') {
      e.preventDefault();
      if (!e.repeat) control({ action: paused ? 'resume' : 'pause' });
      return;
    }
    const kind = keymap[e.key];
    if (!kind) return;
    e.preventDefault();  // arrows must not scroll the page or move the slider
    if (!e.repeat) press(kind);
  }, true);
  for (const kind of ['goal', 'good', 'bad', 'fail'])
    $('btn-' + kind).addEventListener('click', (e) => { e.currentTarget.blur(); press(kind); });
  $('btn-pause').addEventListener('click', (e) => { e.currentTarget.blur(); control({ action: paused ? 'resume' : 'pause' }); });
  $('btn-reset').addEventListener('click', (e) => {
    e.currentTarget.blur();
    if (confirm('Start the training over? The current run stops; its folder is kept.')) control({ action: 'reset' });
  });
  if (live) {  // a participant neither sets the study's session length nor starts over
    const box = $('start-box'), m = $('minutes');
    m.classList.add('hidden');
    box.replaceChildren(document.createTextNode('The session has not started: press Start when you are ready. '), m, $('btn-start'));
    $('btn-reset').classList.add('hidden');
  }
  $('btn-start').addEventListener('click', (e) => {
    e.currentTarget.blur();
    if (live) { control({ action: 'start' }); return; }
    const minutes = Math.round(Number($('minutes').value));
    if (!(minutes >= 1 && minutes <= 120)) { message('the session length must be 1–120 minutes'); return; }
    control({ action: 'start', minutes });
  });
  $('fps').addEventListener('input', () => { $('fps-value').textContent = $('fps').value; });
  $('fps').addEventListener('change', () => { control({ action: 'speed', fps: Number($('fps').value) }); $('fps').blur(); });

  // Under /live/ the study page is the way on: back to it once /api/me says this participant's
  // live step is no longer running (done, stopped, or another step); each 1.5 s.
  async function studyStep() {
    try {
      const r = await fetch('/api/me', { headers: headers() });
      const me = await r.json();
      const l = me.live;
      if (r.ok && !(me.step && l && l.step === me.step.id && l.status === 'running'))
        return location.replace('/?t=' + encodeURIComponent(token));
    } catch { /* the server is away: the banner says so; try again */ }
    setTimeout(studyStep, 1500);
  }

  drawCurve();
  connect();
  if (live && token) studyStep();
})();
