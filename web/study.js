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

function render(state) {
  const box = el('step');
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
    const what = step.type === 'practice' ? `A practice round on ${step.env} (${step.seconds} s).`
                                          : `A training session on ${step.env} (${step.minutes} min).`;
    box.appendChild(node('p', {}, what));
    box.appendChild(node('p', { class: 'muted' }, 'This version of the study server does not run the live page for this step yet (docs/study.md).'));
    box.appendChild(button('Continue', () => api('POST', '/api/done', { step: step.id })));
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
