// REST calls to the daemon and the page's error list. Errors from the API (`{"error", "detail"}`)
// become api_error and are shown to the user by show_error. Runs on the page's main thread.

export class api_error extends Error {
  constructor(status, error, detail) {
    super(`${status} ${error}${detail != null ? ': ' + (typeof detail === 'string' ? detail : JSON.stringify(detail)) : ''}`);
    this.status = status;
    this.error = error;
    this.detail = detail;
  }
}

// The daemon's api_token, when it has one: from ?token= or saved on the Connect tab.
export function api_token() {
  return new URLSearchParams(location.search).get('token') || localStorage.getItem('marionette.api_token') || '';
}

// Sends one request; `body` is JSON unless it is a string (sent as text/plain, e.g. BVH).
export async function api(method, path, body) {
  const init = { method, headers: {} };
  const token = api_token();
  if (token && method !== 'GET') init.headers.authorization = `Bearer ${token}`;
  if (body !== undefined) {
    if (typeof body === 'string') {
      init.headers['content-type'] = 'text/plain';
      init.body = body;
    } else {
      init.headers['content-type'] = 'application/json';
      init.body = JSON.stringify(body);
    }
  }
  let response;
  try {
    response = await fetch(path, init);
  } catch (e) {
    throw new api_error(0, 'daemon unreachable', String(e.message || e));
  }
  const text = await response.text();
  let data = null;
  if (text) {
    try { data = JSON.parse(text); } catch { data = text; }
  }
  if (!response.ok) {
    const error = data && typeof data === 'object' && data.error ? data.error : response.statusText;
    throw new api_error(response.status, error, data && typeof data === 'object' ? data.detail : null);
  }
  return data;
}

// Shows an error at the top right until dismissed (or 12 s pass).
export function show_error(context, err) {
  const box = document.getElementById('errors');
  const item = document.createElement('div');
  item.className = 'error';
  item.setAttribute('role', 'alert');
  const close = document.createElement('button');
  close.textContent = 'dismiss';
  close.addEventListener('click', () => item.remove());
  item.append(close, `${context}: ${err && err.message ? err.message : err}`);
  box.append(item);
  setTimeout(() => item.remove(), 12000);
  while (box.children.length > 5) box.firstChild.remove();
}

// Runs an async action from a button; a failure is shown, never thrown.
export async function guarded(context, action) {
  try {
    return await action();
  } catch (e) {
    show_error(context, e);
    return undefined;
  }
}
