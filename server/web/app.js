// livgo serve web UI: job list, upload form, job details and the 3D map viewer.
// Plain ES module, no framework. viewer.js (and with it three.js) is imported only when a
// map is opened, so the rest of the page works even where three.js was not vendored.

const API = '/api/v1';
const TOKEN_KEY = 'livgo.token';
const POLL_MS = 1000;
const TERMINAL = new Set(['failed', 'completed', 'canceled']);
const LOG_MAX_LINES = 2000;

const $ = (selector) => document.querySelector(selector);

const state = {
  token: localStorage.getItem(TOKEN_KEY) || '',
  info: null,
  jobs: [],
  selectedId: null,
  selectedStatus: null,
  assets: [],
  logNext: 0,
  logDone: false,
  viewer: null,
  ticks: 0,
};

// ---------------------------------------------------------------- helpers

class HttpError extends Error {
  constructor(status, message) {
    super(message);
    this.status = status;
  }
}

/** Creates an element: el('a', {href: '/x', class: 'y', dataset: {id: 1}}, 'text', child). */
function el(tag, attrs = {}, ...children) {
  const node = document.createElement(tag);
  for (const [key, value] of Object.entries(attrs)) {
    if (value === undefined || value === null || value === false) continue;
    if (key === 'class') node.className = value;
    else if (key === 'dataset') Object.assign(node.dataset, value);
    else if (key.startsWith('on')) node.addEventListener(key.slice(2), value);
    else node.setAttribute(key, value === true ? '' : value);
  }
  node.append(...children.filter((c) => c !== undefined && c !== null));
  return node;
}

function authHeaders() {
  return state.token ? { Authorization: `Bearer ${state.token}` } : {};
}

function errorFromBody(status, statusText, text) {
  try {
    const body = JSON.parse(text);
    if (body && typeof body.error === 'string') return body.error;
  } catch {
    // not JSON: fall through
  }
  return `${status} ${statusText || 'error'}`.trim();
}

/** fetch() against the API with the token; throws HttpError with the server's message. */
async function request(path, { method = 'GET', body } = {}) {
  const res = await fetch(API + path, { method, body, headers: authHeaders() });
  if (res.status === 401) needToken();
  if (!res.ok) throw new HttpError(res.status, errorFromBody(res.status, res.statusText, await res.text()));
  return res;
}

async function api(path, options) {
  const res = await request(path, options);
  const text = await res.text();
  return text ? JSON.parse(text) : null;
}

const jobPath = (id) => `/jobs/${encodeURIComponent(id)}`;

/** A plain link to an asset; the token rides along as ?token= since links cannot set headers. */
function assetUrl(id, name) {
  const url = `${API}${jobPath(id)}/assets/${encodeURIComponent(name)}`;
  return state.token ? `${url}?token=${encodeURIComponent(state.token)}` : url;
}

function formatDuration(seconds) {
  if (seconds === null || seconds === undefined || !Number.isFinite(seconds)) return '';
  const s = Math.max(0, Math.round(seconds));
  const h = Math.floor(s / 3600);
  const m = Math.floor((s % 3600) / 60);
  const rest = String(s % 60).padStart(2, '0');
  if (h) return `${h}h ${String(m).padStart(2, '0')}m`;
  return m ? `${m}m ${rest}s` : `${s % 60}s`;
}

function formatBytes(n) {
  if (!Number.isFinite(n)) return '';
  const units = ['B', 'KiB', 'MiB', 'GiB', 'TiB'];
  let i = 0;
  while (n >= 1024 && i < units.length - 1) {
    n /= 1024;
    i += 1;
  }
  return `${i ? n.toFixed(1) : n} ${units[i]}`;
}

function formatTime(iso) {
  return iso ? new Date(iso).toLocaleString() : '';
}

function showMessage(text, isError = true) {
  const box = $('#message');
  box.textContent = text;
  box.classList.toggle('error', isError);
  box.hidden = !text;
}

function setStatus(node, text, isError = false) {
  node.textContent = text;
  node.classList.toggle('error', isError);
}

// ---------------------------------------------------------------- auth

function needToken() {
  const section = $('#auth');
  if (!section.hidden) return;
  section.hidden = false;
  $('#token').value = state.token;
  $('#token').focus();
  showMessage(state.token ? 'The server refused the access token.' : 'This server requires an access token.');
}

function setToken(token) {
  state.token = token;
  if (token) localStorage.setItem(TOKEN_KEY, token);
  else localStorage.removeItem(TOKEN_KEY);
}

$('#token-form').addEventListener('submit', (event) => {
  event.preventDefault();
  setToken($('#token').value.trim());
  $('#auth').hidden = true;
  showMessage('');
  loadInfo();
  if (state.selectedId) loadAssets();
});

$('#token-clear').addEventListener('click', () => {
  setToken('');
  $('#token').value = '';
});

// ---------------------------------------------------------------- server info

async function loadInfo() {
  try {
    const info = await api('/info');
    state.info = info;
    const parts = [
      info.version && `v${info.version}`,
      `${info.workers} worker${info.workers === 1 ? '' : 's'}`,
      `${info.running ?? 0} running`,
      `${info.queue_length ?? 0} queued`,
    ];
    $('#server-info').textContent = parts.filter(Boolean).join(' · ');
    const select = $('#preset');
    if (select.options.length <= 1) {
      for (const preset of info.presets || []) select.append(el('option', { value: preset }, preset));
    }
    if (info.auth_required && !state.token) needToken();
  } catch (error) {
    if (error.status !== 401) $('#server-info').textContent = `server info unavailable: ${error.message}`;
  }
}

// ---------------------------------------------------------------- job list

function createRow(id) {
  const action = (name, label) =>
    el('button', { type: 'button', class: name, dataset: { action: name } }, label);
  const row = el(
    'tr',
    { class: 'job', dataset: { id } },
    el('td', { class: 'name' }),
    el('td', { class: 'id' }, el('code', {}, id)),
    el('td', { class: 'status' }, el('span', { class: 'status-name' }), el('div', { class: 'job-error error' })),
    el('td', { class: 'progress' }, el('progress', { max: 100, value: 0 }), el('span', { class: 'pct' })),
    el('td', { class: 'stage' }),
    el('td', { class: 'eta' }),
    el(
      'td',
      { class: 'actions' },
      el('a', { href: '#details', class: 'details' }, 'details'),
      action('cancel', 'Cancel'),
      action('restart', 'Restart'),
      action('delete', 'Delete'),
    ),
  );
  row.addEventListener('click', (event) => {
    const button = event.target.closest('button');
    if (button) {
      jobAction(id, button.dataset.action);
      return;
    }
    if (event.target.closest('a.details')) event.preventDefault();
    selectJob(id);
  });
  return row;
}

function updateRow(row, job) {
  const status = job.status?.name || 'unknown';
  const progress = Math.max(0, Math.min(100, Number(job.progress) || 0));
  row.dataset.status = status;
  row.classList.toggle('selected', job.id === state.selectedId);
  row.querySelector('.name').textContent = job.name || '(unnamed)';
  const statusName = row.querySelector('.status-name');
  statusName.textContent = status;
  statusName.className = `status-name badge status-${status}`;
  row.querySelector('.job-error').textContent = job.error || '';
  row.querySelector('progress').value = progress;
  row.querySelector('.pct').textContent = `${Math.round(progress)}%`;
  row.querySelector('.stage').textContent = job.stage || '';
  row.querySelector('.eta').textContent = status === 'running' ? formatDuration(job.eta_s) : '';
  row.querySelector('button.cancel').disabled = TERMINAL.has(status);
  row.querySelector('button.restart').disabled = !TERMINAL.has(status);
}

function renderJobs(jobs) {
  const tbody = $('#jobs tbody');
  const rows = new Map([...tbody.children].map((row) => [row.dataset.id, row]));
  let previous = null;
  for (const job of jobs) {
    const row = rows.get(job.id) || createRow(job.id);
    rows.delete(job.id);
    updateRow(row, job);
    const expected = previous ? previous.nextSibling : tbody.firstChild;
    if (row !== expected) tbody.insertBefore(row, expected);
    previous = row;
  }
  for (const stale of rows.values()) stale.remove();
  $('#jobs-empty').hidden = jobs.length > 0;
}

async function refreshJobs() {
  try {
    const { jobs } = await api('/jobs');
    state.jobs = jobs || [];
    renderJobs(state.jobs);
    if ($('#message').dataset.source === 'poll') {
      showMessage('');
      delete $('#message').dataset.source;
    }
    if (state.selectedId) {
      const job = state.jobs.find((j) => j.id === state.selectedId);
      if (job) updateDetails(job);
      else closeDetails();
    }
  } catch (error) {
    if (error.status !== 401) {
      showMessage(`Cannot list jobs: ${error.message}`);
      $('#message').dataset.source = 'poll';
    }
  }
}

async function poll() {
  await refreshJobs();
  if (state.selectedId) await refreshLog();
  state.ticks += 1;
  if (state.ticks % 5 === 0) await loadInfo();
  setTimeout(poll, POLL_MS);
}

async function jobAction(id, action) {
  try {
    if (action === 'delete') {
      if (!window.confirm(`Delete job ${id} and all its files?`)) return;
      await api(jobPath(id), { method: 'DELETE' });
      if (id === state.selectedId) closeDetails();
    } else {
      await api(`${jobPath(id)}/${action}`, { method: 'POST' });
    }
    await refreshJobs();
  } catch (error) {
    showMessage(`${action} ${id}: ${error.message}`);
  }
}

// ---------------------------------------------------------------- upload

function checkUpload(files, setLines) {
  if (!files.length) return 'Choose at least one log file.';
  const bad = setLines.find((line) => !/^[^=\s]+\s*=/.test(line));
  if (bad) return `Override "${bad}" is not key=value.`;
  const limit = state.info?.max_upload_bytes;
  const total = [...files, ...$('#config').files].reduce((sum, f) => sum + f.size, 0);
  if (limit && total > limit) return `Upload of ${formatBytes(total)} exceeds the server limit of ${formatBytes(limit)}.`;
  return null;
}

function submitJob(event) {
  event.preventDefault();
  const form = event.target;
  const status = $('#upload-status');
  const progress = $('#upload-progress');
  const files = $('#files').files;
  const setLines = $('#set').value.split('\n').map((s) => s.trim()).filter((s) => s && !s.startsWith('#'));
  delete status.dataset.jobId;
  delete status.dataset.error;

  const problem = checkUpload(files, setLines);
  if (problem) {
    status.dataset.error = '1';
    setStatus(status, problem, true);
    return;
  }

  const data = new FormData();
  for (const file of files) data.append('files', file, file.name);
  const config = $('#config').files[0];
  if (config) data.append('config', config, config.name);
  if ($('#preset').value) data.append('preset', $('#preset').value);
  for (const line of setLines) data.append('set', line);
  const name = $('#name').value.trim();
  if (name) data.append('name', name);

  // XMLHttpRequest rather than fetch: it reports upload progress.
  const xhr = new XMLHttpRequest();
  xhr.open('POST', `${API}/jobs`);
  for (const [key, value] of Object.entries(authHeaders())) xhr.setRequestHeader(key, value);
  xhr.upload.addEventListener('progress', (e) => {
    if (e.lengthComputable) progress.value = (100 * e.loaded) / e.total;
  });
  const done = () => {
    $('#submit').disabled = false;
    progress.hidden = true;
  };
  xhr.addEventListener('load', () => {
    done();
    if (xhr.status === 401) needToken();
    if (xhr.status < 200 || xhr.status >= 300) {
      status.dataset.error = String(xhr.status);
      setStatus(status, `Upload failed: ${errorFromBody(xhr.status, xhr.statusText, xhr.responseText)}`, true);
      return;
    }
    let id = '';
    try {
      id = JSON.parse(xhr.responseText).id;
    } catch {
      // handled below
    }
    if (!id) {
      status.dataset.error = 'no-id';
      setStatus(status, 'Upload finished but the server sent no job id.', true);
      return;
    }
    status.dataset.jobId = id;
    setStatus(status, `Job ${id} created.`);
    form.reset();
    selectJob(id);
    refreshJobs();
  });
  xhr.addEventListener('error', () => {
    done();
    status.dataset.error = 'network';
    setStatus(status, 'Upload failed: the server could not be reached.', true);
  });
  $('#submit').disabled = true;
  progress.value = 0;
  progress.hidden = false;
  setStatus(status, 'Uploading…');
  xhr.send(data);
}

$('#upload-form').addEventListener('submit', submitJob);

// ---------------------------------------------------------------- job details

function selectJob(id) {
  if (state.selectedId !== id) {
    state.selectedId = id;
    state.selectedStatus = null;
    state.assets = [];
    state.logNext = 0;
    state.logDone = false;
    $('#log').textContent = '';
    $('#assets').replaceChildren();
    $('#view-btn').hidden = true;
    $('#viewer-card').hidden = true;
  }
  $('#details').hidden = false;
  for (const row of document.querySelectorAll('#jobs tr.job')) {
    row.classList.toggle('selected', row.dataset.id === id);
  }
  const job = state.jobs.find((j) => j.id === id);
  if (job) updateDetails(job);
  else $('#details-title').textContent = id;
  loadAssets();
  refreshLog();
}

function closeDetails() {
  state.selectedId = null;
  $('#details').hidden = true;
}

function updateDetails(job) {
  const status = job.status?.name || 'unknown';
  $('#details-title').textContent = `${job.name || '(unnamed)'} (${job.id})`;
  const timings = job.timings || {};
  const files = (job.files || []).map((f) => `${f.name} (${formatBytes(f.size)})`).join(', ');
  $('#details-summary').textContent = [
    `status: ${status}`,
    job.created_at && `created ${formatTime(job.created_at)}`,
    job.started_at && `started ${formatTime(job.started_at)}`,
    job.finished_at && `finished ${formatTime(job.finished_at)}`,
    Number.isFinite(timings.queued_s) && `queued ${formatDuration(timings.queued_s)}`,
    Number.isFinite(timings.processing_s) && `processing ${formatDuration(timings.processing_s)}`,
    files && `files: ${files}`,
  ].filter(Boolean).join(' · ');
  const errorBox = $('#details-error');
  errorBox.textContent = job.error || '';
  errorBox.hidden = !job.error;
  if (state.selectedStatus !== null && state.selectedStatus !== status) {
    state.logDone = false;
    loadAssets();
  }
  state.selectedStatus = status;
}

async function loadAssets() {
  const id = state.selectedId;
  if (!id) return;
  const list = $('#assets');
  let assets = [];
  try {
    ({ assets } = await api(`${jobPath(id)}/assets`));
  } catch (error) {
    if (id !== state.selectedId) return;
    list.replaceChildren(el('li', { class: 'muted' }, error.status === 404 ? 'No assets yet.' : error.message));
    $('#view-btn').hidden = true;
    return;
  }
  if (id !== state.selectedId) return;
  state.assets = assets || [];
  const items = state.assets.map((a) =>
    el(
      'li',
      {},
      el('a', { href: assetUrl(id, a.name), download: a.name, dataset: { name: a.name } }, a.name),
      el('span', { class: 'muted' }, ` ${formatBytes(a.size)}${a.type ? ` · ${a.type}` : ''}`),
    ),
  );
  if (!items.length) items.push(el('li', { class: 'muted' }, 'No assets yet.'));
  else if (!state.assets.some((a) => a.name === 'all.zip')) {
    items.push(el('li', {}, el('a', { href: assetUrl(id, 'all.zip'), download: `${id}.zip`, dataset: { name: 'all.zip' } }, 'all.zip'),
      el('span', { class: 'muted' }, ' everything as one zip')));
  }
  list.replaceChildren(...items);
  $('#view-btn').hidden = !state.assets.some((a) => a.name === 'map.ply');
}

async function refreshLog() {
  const id = state.selectedId;
  if (!id || state.logDone || !$('#log-box').open) return;
  try {
    const { lines = [], next } = await api(`${jobPath(id)}/log?since=${state.logNext}`);
    if (id !== state.selectedId) return;
    if (Number.isFinite(next)) state.logNext = next;
    if (lines.length) {
      const pre = $('#log');
      const all = (pre.textContent ? `${pre.textContent}\n` : '') + lines.join('\n');
      pre.textContent = all.split('\n').slice(-LOG_MAX_LINES).join('\n');
      pre.scrollTop = pre.scrollHeight;
    } else if (TERMINAL.has(state.selectedStatus)) {
      state.logDone = true;
    }
  } catch {
    // the log is a convenience: ignore its errors
  }
}

$('#log-box').addEventListener('toggle', () => refreshLog());

// ---------------------------------------------------------------- 3D viewer

async function fetchAsset(id, name) {
  return request(`${jobPath(id)}/assets/${encodeURIComponent(name)}`);
}

async function openViewer() {
  const id = state.selectedId;
  if (!id) return;
  const status = $('#viewer-status');
  const count = $('#point-count');
  count.textContent = '';
  delete count.dataset.count;
  $('#viewer-card').hidden = false;
  $('#viewer-card').scrollIntoView({ block: 'nearest' });
  setStatus(status, 'Loading the 3D library…');
  let viewerModule;
  try {
    viewerModule = await import('./viewer.js');
  } catch (error) {
    console.warn('viewer.js did not load', error);
    setStatus(status, 'The 3D library (three.js) is missing on this server: run scripts/vendor_web.sh BUILD to vendor it.', true);
    return;
  }
  try {
    setStatus(status, 'Downloading map.ply…');
    const ply = await (await fetchAsset(id, 'map.ply')).arrayBuffer();
    const trajectoryName = ['trajectory_enu.tum', 'trajectory_local.tum'].find((n) => state.assets.some((a) => a.name === n));
    const trajectory = trajectoryName ? await (await fetchAsset(id, trajectoryName)).text() : null;
    if (id !== state.selectedId) return;
    setStatus(status, 'Building the scene…');
    if (!state.viewer) state.viewer = new viewerModule.MapViewer($('#viewer'));
    const result = state.viewer.show(ply, trajectory);
    const job = state.jobs.find((j) => j.id === id);
    setStatus(status, [
      `job ${job?.name || id}`,
      result.trajectoryPoints ? `${trajectoryName} (${result.trajectoryPoints} poses)` : 'no trajectory',
      `coloured by ${result.colouring}`,
    ].join(' · '));
    count.textContent = `${result.points} points`;
    count.dataset.count = String(result.points);
  } catch (error) {
    console.error(error);
    setStatus(status, `Cannot show the map: ${error.message}`, true);
  }
}

$('#view-btn').addEventListener('click', openViewer);

// ---------------------------------------------------------------- start

loadInfo();
poll();
