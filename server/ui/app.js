// The page `specula serve` serves at / (server/ui/): pick or paste a scene, see the server's
// validation as you type, submit it, watch the job (progress, ETA, error estimate, rays/s from the
// event stream, the partial image as passes land), cancel it, download the image, browse the jobs.
// Plain JavaScript, no build step. The API token, when the server asks for one, is kept in this
// tab's sessionStorage and sent as a header, never in a URL; so images and events are fetched
// (with the header), not linked.
'use strict';

const $ = (id) => document.getElementById(id);
const state = {
  token: sessionStorage.getItem('specula-token') || '',
  job: null,          // the id of the job on show
  follow: null,       // AbortController of its event stream
  lastSamples: -1,    // samples_done when the preview was last fetched
  previewBusy: false,
  previewPending: null,  // the status of a finished job whose final image waits for the fetch in flight
  previewUrl: null,
  finalShown: false,
  validateSeq: 0,
  validateTimer: null,
  thumbs: new Map(),  // job id -> object URL of its thumbnail
};

class ProblemError extends Error {
  constructor(problem) {
    super(problem.detail || problem.title || `HTTP ${problem.status}`);
    this.problem = problem;
  }
}

function authHeaders(extra) {
  const h = Object.assign({}, extra || {});
  if (state.token) h.Authorization = 'Bearer ' + state.token;
  return h;
}

async function problemOf(res) {
  try {
    return await res.json();
  } catch (e) {
    return { status: res.status, title: res.statusText || `HTTP ${res.status}` };
  }
}

// fetch with the token; a 401 opens the token form and throws.
async function api(path, opts = {}) {
  const res = await fetch(path, Object.assign({}, opts, { headers: authHeaders(opts.headers) }));
  if (res.status === 401) {
    askToken(state.token ? 'the server refused this token' : 'this server needs its API token');
    throw new ProblemError(await problemOf(res));
  }
  return res;
}

function askToken(note) {
  $('token-form').hidden = false;
  $('token-note').textContent = note;
}

$('token-form').addEventListener('submit', (e) => {
  e.preventDefault();
  state.token = $('token').value.trim();
  sessionStorage.setItem('specula-token', state.token);
  $('token').value = '';
  $('token-note').textContent = 'token kept for this tab';
  start();
});

function randomKey() {
  const bytes = new Uint8Array(16);
  crypto.getRandomValues(bytes);
  return Array.from(bytes, (b) => b.toString(16).padStart(2, '0')).join('');
}

function escapeHtml(s) {
  return String(s).replace(/[&<>"']/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;', "'": '&#39;' })[c]);
}

// A problem document as HTML: its detail, then every error with its JSON Pointer.
function problemHtml(p) {
  const errors = Array.isArray(p.errors) ? p.errors : [];
  let html = errors.length ? `${errors.length} ${errors.length === 1 ? 'error' : 'errors'}:`
                           : escapeHtml(p.detail || p.title || `HTTP ${p.status}`);
  if (errors.length) {
    html += '<ul>' + p.errors.map((e) =>
      `<li><code class="pointer">${escapeHtml(e.pointer === '' ? '(document)' : e.pointer)}</code> ${escapeHtml(e.message)}</li>`).join('') + '</ul>';
  }
  return html;
}

// ---- the scene editor ----------------------------------------------------------------------

async function loadScenes() {
  const pick = $('scene-pick');
  try {
    const res = await api('/v1/scenes');
    if (!res.ok) return;
    const { scenes } = await res.json();
    pick.length = 1;
    for (const s of scenes) pick.add(new Option(s.name, s.name));
  } catch (e) { /* the token form is open */ }
}

$('scene-pick').addEventListener('change', async () => {
  const name = $('scene-pick').value;
  if (!name) return;
  const res = await api('/v1/scenes/' + encodeURIComponent(name));
  if (!res.ok) return showValidation(await problemOf(res));
  $('scene').value = await res.text();
  validateNow();
});

$('scene-file').addEventListener('change', async () => {
  const file = $('scene-file').files[0];
  if (!file) return;
  $('scene').value = await file.text();
  $('scene-pick').value = '';
  validateNow();
});

$('scene').addEventListener('input', () => {
  clearTimeout(state.validateTimer);
  $('submit').disabled = true;
  state.validateTimer = setTimeout(validateNow, 300);
});

function showValidation(problem) {
  const v = $('validation');
  if (!problem) {
    v.className = 'validation ok';
    v.textContent = 'valid scene';
    return;
  }
  v.className = 'validation';
  v.innerHTML = problemHtml(problem);
}

async function validateNow() {
  const text = $('scene').value;
  const seq = ++state.validateSeq;
  if (!text.trim()) {
    $('validation').textContent = '';
    $('submit').disabled = true;
    return;
  }
  try {
    const res = await api('/v1/validate', { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: text });
    if (seq !== state.validateSeq) return;  // a newer edit is being checked
    const ok = res.status === 204;
    showValidation(ok ? null : await problemOf(res));
    $('submit').disabled = !ok;
  } catch (e) {
    if (seq === state.validateSeq) $('validation').textContent = e.message;
  }
}

$('submit').addEventListener('click', async () => {
  $('submit').disabled = true;
  $('submit-note').textContent = '';
  try {
    const res = await api('/v1/jobs', {
      method: 'POST',
      headers: { 'Content-Type': 'application/json', 'Idempotency-Key': randomKey() },
      body: $('scene').value,
    });
    if (!res.ok) {
      const p = await problemOf(res);
      $('submit-note').innerHTML = problemHtml(p) + (p.retry_after_s ? ` (retry in ${p.retry_after_s} s)` : '');
      return;
    }
    const status = await res.json();
    watch(status.id, status);
    refreshJobs();
  } catch (e) {
    $('submit-note').textContent = e.message;
  } finally {
    $('submit').disabled = false;
  }
});

// ---- the job on show -----------------------------------------------------------------------

function seconds(s) {
  if (s === null || s === undefined) return '—';
  if (s < 1) return s.toFixed(2) + ' s';
  if (s < 120) return s.toFixed(1) + ' s';
  return Math.floor(s / 60) + ' min ' + Math.round(s % 60) + ' s';
}

function showStatus(s) {
  const p = s.progress || {};
  const terminal = ['succeeded', 'failed', 'canceled'].includes(s.state);
  const fraction = s.state === 'succeeded' ? 1 : (p.fraction || 0);
  $('bar').style.width = (100 * fraction).toFixed(1) + '%';
  $('bar-text').textContent = s.state === 'queued' ? 'queued' : Math.floor(100 * fraction) + '%';
  $('st-state').textContent = s.state + (s.state === 'queued' && s.queue_position !== undefined
    ? ` (position ${s.queue_position}, starts in ${seconds(s.queue_eta_s)})` : '');
  $('st-state').className = 'state-' + s.state;
  $('st-eta').textContent = terminal ? '—' : seconds(p.eta_s);
  const err = s.result ? s.result.error_estimate : p.error_estimate;
  $('st-error').textContent = err === null || err === undefined ? '—' : (100 * err).toFixed(2) + '%';
  const rays = s.result ? s.result.rays : p.rays;
  const elapsed = s.result ? s.result.render_seconds : p.elapsed_s;
  $('st-rays').textContent = rays && elapsed ? (rays / elapsed / 1e6).toFixed(2) + ' M' : '—';
  $('st-samples').textContent = `${p.samples_done || 0} / ${p.samples_planned || 0}`;
  $('st-elapsed').textContent = seconds(elapsed);
  $('cancel').disabled = terminal;
  $('download').disabled = s.state !== 'succeeded';
  $('download').textContent = 'Download ' + (s.image && s.image.format === 'exr' ? 'EXR' : 'PNG');
  const msg = $('job-message');
  msg.hidden = !s.error;
  if (s.error) msg.textContent = `${s.error.reason}: ${s.error.message}`;
  $('job').dataset.state = s.state;
  if (s.state === 'running' && (p.samples_done || 0) !== state.lastSamples) refreshPreview(s, false);
  if (s.state === 'succeeded' && !state.finalShown) {
    if (!s.image || s.image.format === 'png') refreshPreview(s, true);
    else $('preview').dataset.final = 'exr';  // browsers show no EXR: the last preview stays
  }
}

// The partial image (as PNG) while the job runs, the final one once a PNG job succeeded; the
// download button fetches the job's own format.
async function refreshPreview(s, final) {
  if (state.previewBusy) {
    if (final) state.previewPending = s;  // fetched once the one in flight has landed
    return;
  }
  state.previewBusy = true;
  const id = s.id;
  try {
    state.lastSamples = (s.progress || {}).samples_done || 0;
    const url = `/v1/jobs/${id}/image` + (final ? '' : '?partial=1');
    const res = await api(url, { headers: { Accept: 'image/png' } });
    if (!res.ok || id !== state.job) return;
    const blob = await res.blob();
    if (state.previewUrl) URL.revokeObjectURL(state.previewUrl);
    state.previewUrl = URL.createObjectURL(blob);
    const img = $('preview');
    img.dataset.final = final ? 'true' : 'false';
    img.src = state.previewUrl;
    if (final) state.finalShown = true;
  } catch (e) {
    /* shown by the next status */
  } finally {
    state.previewBusy = false;
    const pending = state.previewPending;
    state.previewPending = null;
    if (pending && pending.id === state.job && !state.finalShown) refreshPreview(pending, true);
  }
}

function watch(id, initial) {
  if (state.follow) state.follow.abort();
  state.job = id;
  state.lastSamples = -1;
  state.finalShown = false;
  state.previewPending = null;
  const img = $('preview');
  img.removeAttribute('src');
  delete img.dataset.final;
  $('job-id').textContent = id;
  $('job-empty').hidden = true;
  $('job').hidden = false;
  for (const li of document.querySelectorAll('#jobs li')) li.classList.toggle('current', li.dataset.id === id);
  if (initial) showStatus(initial);
  const ctrl = new AbortController();
  state.follow = ctrl;
  followEvents(id, ctrl).catch(() => {});
}

// The job's server-sent events, read from a fetch (EventSource cannot send the token header).
async function followEvents(id, ctrl) {
  for (let attempt = 0; attempt < 5 && !ctrl.signal.aborted; ++attempt) {
    const res = await api(`/v1/jobs/${id}/events`, { signal: ctrl.signal, headers: { Accept: 'text/event-stream' } });
    if (!res.ok) {
      const p = await problemOf(res);
      $('job-message').hidden = false;
      $('job-message').innerHTML = problemHtml(p);
      return;
    }
    const reader = res.body.getReader();
    const decoder = new TextDecoder();
    let buffer = '';
    for (;;) {
      const { value, done } = await reader.read();
      if (done) break;
      buffer += decoder.decode(value, { stream: true });
      let end;
      while ((end = buffer.indexOf('\n\n')) >= 0) {
        const block = buffer.slice(0, end);
        buffer = buffer.slice(end + 2);
        let event = 'message', data = '';
        for (const line of block.split('\n')) {
          if (line.startsWith('event: ')) event = line.slice(7);
          else if (line.startsWith('data: ')) data += line.slice(6);
        }
        if (!data || id !== state.job) continue;
        showStatus(JSON.parse(data));
        if (event === 'done') {
          refreshJobs();
          return;
        }
      }
    }
    await new Promise((r) => setTimeout(r, 500));  // the stream broke before the end: reconnect
  }
}

$('cancel').addEventListener('click', async () => {
  if (!state.job) return;
  const res = await api(`/v1/jobs/${state.job}/cancel`, { method: 'POST' });
  if (!res.ok && res.status !== 409) {
    $('job-message').hidden = false;
    $('job-message').innerHTML = problemHtml(await problemOf(res));
  }
});

$('download').addEventListener('click', async () => {
  const id = state.job;
  const res = await api(`/v1/jobs/${id}/image`);
  if (!res.ok) return;
  const exr = (res.headers.get('Content-Type') || '').includes('exr');
  const a = document.createElement('a');
  a.href = URL.createObjectURL(await res.blob());
  a.download = `specula-${id}.${exr ? 'exr' : 'png'}`;
  document.body.appendChild(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 10000);
});

// ---- the list of jobs ----------------------------------------------------------------------

async function thumbnail(job, li) {
  const box = li.querySelector('.thumb');
  if (job.state !== 'succeeded' || (job.image && job.image.format !== 'png')) {
    box.innerHTML = `<div class="thumb-none">${escapeHtml(job.state === 'succeeded' ? 'EXR image' : job.state)}</div>`;
    return;
  }
  let url = state.thumbs.get(job.id);
  if (!url) {
    const res = await api(`/v1/jobs/${job.id}/image`, { headers: { Accept: 'image/png' } });
    if (!res.ok) return;
    url = URL.createObjectURL(await res.blob());
    state.thumbs.set(job.id, url);
  }
  box.innerHTML = '';
  const img = new Image();
  img.alt = 'job ' + job.id;
  img.src = url;
  box.appendChild(img);
}

async function refreshJobs() {
  let jobs;
  try {
    const res = await api('/v1/jobs');
    if (!res.ok) return;
    jobs = (await res.json()).jobs;
  } catch (e) {
    return;
  }
  jobs.sort((a, b) => String(b.created_at).localeCompare(String(a.created_at)));
  const list = $('jobs');
  list.innerHTML = '';
  for (const job of jobs) {
    const li = document.createElement('li');
    li.dataset.id = job.id;
    li.dataset.state = job.state;
    li.classList.toggle('current', job.id === state.job);
    li.innerHTML = `<div class="thumb"></div><div><span class="state-${escapeHtml(job.state)}">${escapeHtml(job.state)}</span>
      ${job.image ? `${job.image.width}x${job.image.height}` : ''}</div><div class="mono">${escapeHtml(job.id)}</div>`;
    li.addEventListener('click', () => watch(job.id, job));
    list.appendChild(li);
    thumbnail(job, li).catch(() => {});
  }
}

$('refresh').addEventListener('click', refreshJobs);

async function start() {
  try {
    const res = await api('/v1/jobs');
    if (res.ok) $('token-form').hidden = !state.token;
  } catch (e) {
    return;  // the token form is open
  }
  loadScenes();
  refreshJobs();
  if ($('scene').value.trim()) validateNow();
}

setInterval(() => { if (!document.hidden) refreshJobs(); }, 5000);
start();
