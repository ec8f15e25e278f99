// The participant's page of `gairl study` (docs/study.md): asks the server for this participant's
// state and shows their current step. The token comes from the address (t=…) or from this
// browser's storage; a first visit arrives with the study's participant parameter and puts the
// token it is given into the address, so a reload continues.
'use strict';

const params = new URLSearchParams(location.search);
const el = (id) => document.getElementById(id);
let token = params.get('t') || '';

function showError(message) {
  el('error').textContent = message;
  el('error').classList.toggle('hidden', !message);
}

async function api(method, path, body) {
  const headers = {};
  if (token) headers.Authorization = 'Bearer ' + token;
  if (body !== undefined) headers['Content-Type'] = 'application/json';
  const res = await fetch(path, { method, headers, body: body === undefined ? undefined : JSON.stringify(body) });
  const data = await res.json().catch(() => ({ error: 'the server sent no JSON (' + res.status + ')' }));
  if (!res.ok) throw new Error(data.error || ('HTTP ' + res.status));
  return data;
}

function node(tag, attrs = {}, text) {
  const n = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) n.setAttribute(k, v);
  if (text !== undefined) n.textContent = text;
  return n;
}

function button(label, onClick) {
  const b = node('button', { type: 'button' }, label);
  b.addEventListener('click', async () => {
    b.disabled = true;
    try { render(await onClick()); showError(''); } catch (e) { showError(e.message); b.disabled = false; }
  });
  return b;
}

function itemField(item) {
  const f = node('fieldset', { 'data-item': item.id });
  f.appendChild(node('legend', {}, item.label + (item.required ? '' : ' (optional)')));
  if (item.kind === 'likert') {
    const row = node('div', { class: 'likert' });
    for (let v = 1; v <= item.points; ++v) {
      const l = node('label');
      l.appendChild(node('input', { type: 'radio', name: item.id, value: String(v) }));
      l.appendChild(document.createTextNode(String(v)));
      row.appendChild(l);
    }
    f.appendChild(row);
    const a = node('div', { class: 'anchors' });
    a.appendChild(node('span', {}, item.low || ''));
    a.appendChild(node('span', {}, item.high || ''));
    f.appendChild(a);
  } else if (item.kind === 'choice') {
    for (const o of item.options) {
      const l = node('label');
      l.appendChild(node('input', { type: 'radio', name: item.id, value: o }));
      l.appendChild(document.createTextNode(' ' + o));
      f.appendChild(l);
      f.appendChild(node('br'));
    }
  } else {
    f.appendChild(node('textarea', { name: item.id, maxlength: String(item.max_chars) }));
  }
  return f;
}

function answersOf(step) {
  const out = {};
  for (const item of step.items) {
    if (item.kind === 'text') {
      const v = document.querySelector(`textarea[name="${item.id}"]`).value;
      if (v !== '' || item.required) out[item.id] = v;
    } else {
      const c = document.querySelector(`input[name="${item.id}"]:checked`);
      if (c) out[item.id] = item.kind === 'likert' ? Number(c.value) : c.value;
    }
  }
  return out;
}

// ---- live steps (practice, session): Start/Join, the queue, then the live page ----
// The live view is the page of `gairl serve` served by the study at /live/?t=TOKEN (the server
// forbids framing its pages, so it replaces this page rather than sit in a frame); it comes
// back here when /api/me says the step is over. While queued, /api/me is polled here.
let poll = null;     // the timer polling /api/me while queued
let shownView = '';  // "STEP:VIEW" on screen (liveView); a poll that changes nothing keeps it

function liveWhat(step) {
  return step.type === 'practice'
    ? `A practice round on ${step.env} (${step.seconds} s): your keys work and each press is shown, but nothing is trained.`
    : `A training session on ${step.env} (${step.minutes} min): your key presses teach the agent.`;
}

const queueText = (live) =>
  `Waiting for a free place: you are number ${live.position} of ${live.queued} in the queue. This page moves on by itself.`;

// A live session that ended without completing its step (stopped, or an error): joining again
// starts it over.
const stoppedEarly = (live) => live.status === 'ended' && live.end !== undefined && live.end !== 'done';

// What a live step shows: 'join' (before Start/Join), 'queued', 'live' (the live page) or, for a
// practice round that has ended, 'ended' (a Continue in case the server has not moved on).
function liveView(step, live) {
  if (!live || live.step !== step.id || stoppedEarly(live)) return 'join';
  if (live.status === 'queued') return 'queued';
  return live.status === 'ended' && step.type === 'practice' ? 'ended' : 'live';
}

function renderLive(box, step, live) {
  const view = liveView(step, live);
  if (view === 'join') {
    box.appendChild(node('p', {}, liveWhat(step)));
    if (live && live.step === step.id && stoppedEarly(live))
      box.appendChild(node('p', { class: 'error' }, `The live session stopped before its end (${live.end}). Press the button to start it again.`));
    box.appendChild(button(step.type === 'practice' ? 'Start' : 'Join', async () => {
      await api('POST', '/api/live/join', { step: step.id });
      return api('GET', '/api/me');
    }));
  } else if (view === 'queued') {
    box.appendChild(node('p', {}, liveWhat(step)));
    box.appendChild(node('p', { id: 'queue', class: 'queue' }, queueText(live)));
  } else if (view === 'ended') {
    box.appendChild(node('p', {}, 'The practice round has ended.'));
    box.appendChild(button('Continue', () => api('POST', '/api/done', { step: step.id })));
  } else if (live.status === 'ended') {  // a session's end is being recorded
    box.appendChild(node('p', { id: 'live-note', class: 'muted' }, 'This step has ended; the next one comes in a moment.'));
  } else {
    box.appendChild(node('p', { class: 'muted' }, 'Opening the live task…'));
    location.replace('/live/?t=' + encodeURIComponent(token));
    return;
  }
  shownView = step.id + ':' + view + ':' + live?.status;
  if (view === 'queued' || view === 'live') poll = setTimeout(pollLive, 1000);
}

async function pollLive() {
  poll = null;
  let state;
  try { state = await api('GET', '/api/me'); showError(''); } catch (e) {
    showError('The server did not answer (' + e.message + '); trying again.');
    poll = setTimeout(pollLive, 2000);
    return;
  }
  const step = state.step, live = state.live;
  const view = state.declined || !step || live === undefined ? '' : liveView(step, live);
  if (view && step.id + ':' + view + ':' + live?.status === shownView) {  // the same view: keep it
    if (view === 'queued') el('queue').textContent = queueText(live);
    poll = setTimeout(pollLive, 1000);
    return;
  }
  render(state);
}

function render(state) {
  const box = el('step');
  if (poll) { clearTimeout(poll); poll = null; }
  shownView = '';
  box.replaceChildren();
  el('title').textContent = 'Study: ' + state.study;
  if (state.declined) {
    el('progress').textContent = '';
    box.appendChild(node('p', {}, 'You did not agree to take part. Only your decline and its time were recorded. You may close this page.'));
    return;
  }
  const step = state.step;
  el('progress').textContent = `Step ${state.position + 1} of ${state.steps}`;
  if (step.type === 'consent' || step.type === 'instructions') {
    box.appendChild(node('pre', { class: 'text' }, step.text));
    if (step.type === 'consent') {
      box.appendChild(button('I agree', () => api('POST', '/api/consent', { agree: true })));
      box.appendChild(button('I do not agree', () => api('POST', '/api/consent', { agree: false })));
    } else {
      box.appendChild(button('Continue', () => api('POST', '/api/done', { step: step.id })));
    }
  } else if (step.type === 'practice' || step.type === 'session') {
    if (state.live === undefined) {  // a study server without live steps: the step is a note
      box.appendChild(node('p', {}, liveWhat(step)));
      box.appendChild(node('p', { class: 'muted' }, 'This version of the study server does not run the live page for this step yet (docs/study.md).'));
      box.appendChild(button('Continue', () => api('POST', '/api/done', { step: step.id })));
    } else {
      renderLive(box, step, state.live);
    }
  } else if (step.type === 'questionnaire') {
    const form = node('form');
    for (const item of step.items) form.appendChild(itemField(item));
    box.appendChild(form);
    box.appendChild(button('Submit', () => api('POST', '/api/answers', { step: step.id, answers: answersOf(step) })));
  } else if (step.type === 'completion') {
    box.appendChild(node('p', {}, 'Thank you: you have completed the study.'));
    if (step.code) {
      box.appendChild(node('p', {}, 'Your completion code:'));
      box.appendChild(node('p', { class: 'code' }, step.code));
    }
    if (step.redirect_url) {
      const a = node('a', { href: step.redirect_url, rel: 'noreferrer' }, 'Return to the recruiting site');
      box.appendChild(a);
    }
  }
}

async function start() {
  try {
    if (!token) {
      // The server takes the participant id from the study's parameter of this address.
      const state = await api('POST', '/api/arrive' + location.search, {});
      token = state.token;
      params.set('t', token);
      history.replaceState(null, '', '?' + params.toString());
      render(state);
      return;
    }
    render(await api('GET', '/api/me'));
  } catch (e) {
    showError(e.message);
  }
}

start();
