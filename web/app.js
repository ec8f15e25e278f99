// The live page's logic: the event stream (frames, episodes, feedback, status), the feedback keys
// and buttons, the controls, the learning curve and the reconnect message. window.gairlPage
// exposes the page's state for the browser test.
'use strict';

(function () {
  const $ = (id) => document.getElementById(id);
  const token = new URLSearchParams(location.search).get('token') || '';
  const page = {
    framesDrawn: 0,       // frames painted
    frame: null,          // the frame on screen
    shownAt: 0,           // s, performance clock, when it was painted
    presses: [],          // server answers to this page's presses
    errors: [],           // failed presses or controls
    state: null,          // the last status
    episodes: [],         // {episode, phase, return, length}
    received: [],         // "episode:step" of the latest frames received (the test checks credit)
    metrics: {},          // the last metrics: hrn_loss, h_updates, accuracy, gairl_reward
    connected: false,
  };
  window.gairlPage = page;

  const canvas = $('scene'), ctx = canvas.getContext('2d');
  const curve = $('curve'), cctx = curve.getContext('2d');
  let pending = null;     // the newest frame received, not yet painted
  let scale = 2;          // value of N (from the status)
  let paused = false, mode = 'train';

  function headers() {
    return { 'Content-Type': 'application/json', Authorization: 'Bearer ' + token };
  }
  function message(text) { $('message').textContent = text || ''; }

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
    if (fit(curve, 200 / 360)) drawCurve();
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
      $('episode').textContent = f.episode;
      $('step').textContent = f.step;
      $('ret').textContent = (f.return ?? 0).toFixed(1);
      $('alpha').textContent = f.alpha;
      if (f.gairl_reward != null) $('m-gairl').textContent = f.gairl_reward.toFixed(3);
      if (f.phase) setPhase(f.phase);
    }
    requestAnimationFrame(paint);
  }
  requestAnimationFrame(paint);

  function setPhase(p) {
    const names = { part1: 'Part 1 · GAIL + feedback', part2: 'Part 2 · GAIRL', replay: 'replay', watch: 'watch (random actions)' };
    $('phase').textContent = names[p] || p;
  }

  // ---- learning curve: true return per episode, its running mean, and the episode's summed
  // GAIRL reward (what the agent optimises) on its own axis at the right ----
  function drawCurve() {
    fit(curve, 200 / 360);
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
    page.state = s;
    mode = s.mode;
    $('env').textContent = s.env;
    $('status').textContent = s.status + (s.run_dir ? ' · ' + s.run_dir : '');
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
    }
    const training = s.mode === 'train' && s.feedback !== null;
    for (const id of ['btn-goal', 'btn-good', 'btn-bad', 'btn-fail']) $(id).disabled = !training;
    if (s.feedback) applyCounts(s.feedback);
    applyMetrics(s.metrics || {});
    if (s.status === 'finished' && s.result && s.result.return !== undefined)
      message(`run finished: GAIRL return ${s.result.return.toFixed(1)} ± ${s.result.return_std.toFixed(1)}`);
    else if (s.status === 'error' && s.result) message('run failed: ' + s.result.message);
  }
  // H's loss (with its update count), D's accuracies, the last shown step's GAIRL reward.
  function applyMetrics(m) {
    page.metrics = m;
    $('m-hrn').textContent = m.hrn_loss == null ? '—'
      : m.hrn_loss.toFixed(4) + (m.h_updates ? ` (${m.h_updates} updates)` : '');
    $('m-acc').textContent = m.accuracy == null ? '—'
      : `expert ${m.accuracy.expert.toFixed(2)} · generator ${m.accuracy.generator.toFixed(2)}`;
    if (m.gairl_reward !== undefined)
      $('m-gairl').textContent = m.gairl_reward == null ? '—' : m.gairl_reward.toFixed(3);
  }
  function applyCounts(c) {
    for (const k of ['presses', 'goal', 'good', 'bad', 'fail', 'events']) $('c-' + k).textContent = c[k];
  }
  function addLog(line) {
    const el = $('log');
    el.textContent += line + '\n';
    el.scrollTop = el.scrollHeight;
  }

  // ---- the event stream; EventSource reconnects by itself, the banner says so ----
  function connect() {
    if (!token) {
      $('banner').textContent = 'No session token: open the address that gairl serve printed (…/?token=…).';
      $('banner').classList.remove('hidden');
      return;
    }
    const es = new EventSource('/api/events?token=' + encodeURIComponent(token));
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
    es.addEventListener('state', (e) => {
      const s = JSON.parse(e.data);
      page.episodes = s.episodes || [];
      $('log').textContent = '';
      (s.log || []).forEach(addLog);
      applyStatus(s);
      drawCurve();
    });
    es.addEventListener('status', (e) => applyStatus(JSON.parse(e.data)));
    es.addEventListener('run', (e) => { page.episodes = []; drawCurve(); applyStatus(JSON.parse(e.data)); });
    es.addEventListener('frame', (e) => {
      pending = JSON.parse(e.data);
      page.received.push(pending.episode + ':' + pending.step);
      if (page.received.length > 4000) page.received.splice(0, 2000);
    });
    es.addEventListener('episode', (e) => { page.episodes.push(JSON.parse(e.data)); drawCurve(); });
    es.addEventListener('feedback', (e) => applyCounts(JSON.parse(e.data).counts));
    es.addEventListener('metrics', (e) => applyMetrics(JSON.parse(e.data)));
    es.addEventListener('log', (e) => addLog(JSON.parse(e.data).line));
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
    if (mode !== 'train') { message('this session only shows a policy: feedback trains nothing'); return; }
    if (!page.frame) { message('no step shown yet'); return; }
    const value = { goal: scale, good: 1, bad: -1, fail: -scale }[kind];
    const body = { value, step_id: page.frame.id, client_time: performance.now() / 1000, shown_time: page.shownAt };
    flash(kind, value);
    try {
      const r = await fetch('/api/feedback', { method: 'POST', headers: headers(), body: JSON.stringify(body) });
      const j = await r.json();
      if (!r.ok) { page.errors.push(j); message(j.error || ('HTTP ' + r.status)); return; }
      page.presses.push({ ...j, kind, step_id: body.step_id });
      applyCounts(j.counts);
      message('');
    } catch (err) {
      page.errors.push({ error: String(err) });
      message('feedback not sent: ' + err);
    }
  }
  async function control(body) {
    try {
      const r = await fetch('/api/control', { method: 'POST', headers: headers(), body: JSON.stringify(body) });
      const j = await r.json();
      if (!r.ok) { page.errors.push(j); message(j.error); return; }
      applyStatus(j.state);
    } catch (err) { message('control not sent: ' + err); }
  }

  const keymap = { ArrowUp: 'good', w: 'good', W: 'good', ArrowDown: 'bad', s: 'bad', S: 'bad',
                   g: 'goal', G: 'goal', f: 'fail', F: 'fail' };
  window.addEventListener('keydown', (e) => {
    if (e.ctrlKey || e.metaKey || e.altKey) return;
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
  $('fps').addEventListener('input', () => { $('fps-value').textContent = $('fps').value; });
  $('fps').addEventListener('change', () => { control({ action: 'speed', fps: Number($('fps').value) }); $('fps').blur(); });

  drawCurve();
  connect();
})();
