// The page's data as the C++ writer embeds it: a JSON <script id="flotilla-meta"> and the binary
// payload as base64 in <script class="flotilla-data"> chunks (each whole groups of 3 bytes).

export function readMeta() {
  const el = document.getElementById('flotilla-meta');
  if (!el) throw new Error('this page holds no data (no flotilla-meta)');
  return JSON.parse(el.textContent);
}

function decodeChunk(text) {
  if (Uint8Array.fromBase64) return Uint8Array.fromBase64(text);
  const bin = atob(text);
  const out = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) out[i] = bin.charCodeAt(i);
  return out;
}

// the payload as one ArrayBuffer of `bytes` bytes; throws when the chunks do not add up
export function readPayload(bytes) {
  const out = new Uint8Array(bytes);
  let at = 0;
  for (const el of document.querySelectorAll('script.flotilla-data')) {
    const chunk = decodeChunk(el.textContent.trim());
    if (at + chunk.length > bytes) throw new Error('the page\'s data are longer than its header says');
    out.set(chunk, at);
    at += chunk.length;
    el.textContent = '';  // the text is no longer needed
  }
  if (at !== bytes) throw new Error(`the page's data are ${at} bytes, its header says ${bytes}`);
  return out.buffer;
}

// the figures' colours (render/figures)
export const colours = {
  leader: '#d62728',
  follower: '#1f77b4',
  desired: '#2ca02c',
  triangle: '#333333',
  obstacle: '#9a9a9a',
  collision: '#ff00ff',
  curves: ['#1f77b4', '#ff7f0e', '#2ca02c', '#9467bd', '#8c564b', '#e377c2', '#7f7f7f', '#bcbd22', '#17becf'],
};

export function fmt(x, digits = 4) {
  if (x === null || x === undefined || Number.isNaN(x)) return '–';
  if (x === 0) return '0';
  const a = Math.abs(x);
  if (a >= 1e5 || a < 1e-3) return x.toExponential(digits - 1);
  return x.toPrecision(digits);
}

export function showError(message) {
  document.body.innerHTML = '';
  const p = document.createElement('pre');
  p.id = 'flotilla-error';
  p.textContent = 'This page cannot show its run: ' + message;
  document.body.appendChild(p);
}
