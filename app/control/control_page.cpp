// SPDX-License-Identifier: MIT
// The control page: one HTML page and its script, served from the binary (no file
// is read to serve them). Built for a phone: one column, large targets. It uses
// only the JSON API (control_api.hpp); a token given as #token=... in the address
// is kept in the browser's local storage and sent as a bearer header.
#include "app/control/control_api.hpp"

namespace fabmark::control {

namespace {

constexpr char kPage[] = R"html(<!doctype html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>fabmark</title>
<style>
  body { font-family: system-ui, sans-serif; margin: 0; background: #111; color: #eee; }
  main { max-width: 36rem; margin: 0 auto; padding: 0.8rem; }
  h1 { font-size: 1.3rem; margin: 0.2rem 0 0.6rem; }
  h2 { font-size: 1rem; margin: 1rem 0 0.4rem; color: #aaa; font-weight: 600; }
  .grid { display: grid; grid-template-columns: repeat(3, 1fr); gap: 0.4rem; }
  button { font-size: 1rem; padding: 0.8rem 0.3rem; border-radius: 0.5rem; border: 2px solid #444;
           background: #222; color: #eee; }
  button.chosen { border-color: #4c9; background: #1d3a2d; }
  input[type=range] { width: 100%; height: 2rem; }
  label.row { display: flex; align-items: center; gap: 0.6rem; font-size: 1rem; padding: 0.4rem 0; }
  input[type=checkbox] { width: 1.6rem; height: 1.6rem; }
  .views { display: grid; grid-template-columns: 1fr 1fr; gap: 0.4rem; }
  .views figure { margin: 0; }
  .views img { width: 100%; aspect-ratio: 16 / 10; object-fit: contain; background: #000; border-radius: 0.3rem; }
  figcaption { font-size: 0.8rem; color: #aaa; }
  table { width: 100%; border-collapse: collapse; font-size: 0.95rem; }
  td { padding: 0.25rem 0; border-bottom: 1px solid #222; }
  td:last-child { text-align: right; font-variant-numeric: tabular-nums; }
  #message { min-height: 1.2rem; color: #f99; font-size: 0.9rem; }
  #token-form { display: none; gap: 0.4rem; }
  #token-form input { flex: 1; font-size: 1rem; padding: 0.5rem; }
</style>
</head>
<body>
<main>
<h1>fabmark</h1>
<form id="token-form"><input id="token" type="password" placeholder="the control page's token" autocomplete="off">
<button type="submit">Use</button></form>
<div class="views">
  <figure><img id="projector-view" alt="projector frame"><figcaption>projector</figcaption></figure>
  <figure><img id="ir-view" alt="IR view"><figcaption>IR camera (left)</figcaption></figure>
</div>
<h2>Texture</h2>
<div class="grid" id="textures">
  <button data-texture="brick">brick</button>
  <button data-texture="giraffe">giraffe</button>
  <button data-texture="cheetah">cheetah</button>
  <button data-texture="checker">checker</button>
  <button data-texture="uniform">uniform</button>
  <button data-texture="rainbow">rainbow</button>
</div>
<div class="grid" id="pictures"></div>
<label class="row">Your picture <input id="upload" type="file" accept="image/png,image/jpeg"></label>
<h2>Specular</h2>
<input id="specular" type="range" min="0" max="1" step="0.05" value="0">
<label class="row"><input id="compensation" type="checkbox" checked> Compensation (markers hidden)</label>
<div id="message"></div>
<h2>Status</h2>
<table>
  <tr><td>Frame rate</td><td id="rate">-</td></tr>
  <tr><td>Pose</td><td id="pose">-</td></tr>
  <tr><td>Compensation error</td><td id="error">-</td></tr>
  <tr><td>Shown</td><td id="shown">-</td></tr>
  <tr><td>Printed markers</td><td id="appearance">-</td></tr>
  <tr><td>Rig</td><td id="rig">-</td></tr>
</table>
</main>
<script src="/control.js"></script>
</body>
</html>
)html";

constexpr char kScript[] = R"js('use strict';
const tokenKey = 'fabmark-control-token';
const fromAddress = location.hash.match(/token=([^&]+)/);
if (fromAddress) {
  localStorage.setItem(tokenKey, decodeURIComponent(fromAddress[1]));
  history.replaceState(null, '', location.pathname);  // the token leaves the address bar
}
const $ = (id) => document.getElementById(id);
const say = (text) => { $('message').textContent = text || ''; };

async function api(path, options = {}) {
  options.headers = Object.assign({}, options.headers || {});
  const token = localStorage.getItem(tokenKey);
  if (token) options.headers['Authorization'] = 'Bearer ' + token;
  const reply = await fetch('/api/' + path, options);
  if (reply.status === 401) $('token-form').style.display = 'flex';
  return reply;
}

async function send(look) {
  const reply = await api('look', { method: 'POST', headers: { 'Content-Type': 'application/json' },
                                    body: JSON.stringify(look) });
  const body = await reply.json();
  if (!reply.ok) { say(body.error); return; }
  say('');
  mark(body);
}

function mark(look) {
  for (const b of document.querySelectorAll('button[data-texture]'))
    b.classList.toggle('chosen', b.dataset.texture === look.texture);
  $('specular').value = look.specular;
  $('compensation').checked = look.compensation;
}

async function loadTextures() {
  const reply = await api('textures');
  if (!reply.ok) return;
  const t = await reply.json();
  const box = $('pictures');
  box.textContent = '';
  for (const p of t.pictures) {
    const b = document.createElement('button');
    b.dataset.texture = p.name;
    b.textContent = 'picture ' + (p.slot + 1);
    b.title = p.name;
    b.addEventListener('click', () => send({ texture: p.name }));
    box.appendChild(b);
  }
  const look = await api('look');
  if (look.ok) mark(await look.json());
}

for (const b of document.querySelectorAll('#textures button'))
  b.addEventListener('click', () => send({ texture: b.dataset.texture }));
$('specular').addEventListener('change', (e) => send({ specular: Number(e.target.value) }));
$('compensation').addEventListener('change', (e) => send({ compensation: e.target.checked }));
$('upload').addEventListener('change', async (e) => {
  const file = e.target.files[0];
  if (!file) return;
  say('uploading ' + file.name + '...');
  const reply = await api('textures', { method: 'POST', headers: { 'Content-Type': file.type }, body: file });
  const body = await reply.json();
  if (!reply.ok) { say(body.error); return; }
  await loadTextures();
  await send({ texture: body.name });
});
$('token-form').addEventListener('submit', (e) => {
  e.preventDefault();
  localStorage.setItem(tokenKey, $('token').value);
  $('token-form').style.display = 'none';
  loadTextures();
});

async function refreshStatus() {
  try {
    const reply = await api('status');
    if (!reply.ok) return;
    const s = await reply.json();
    $('rate').textContent = s.frame_rate_hz.toFixed(1) + ' fps' + (s.ir_pairs_flow ? '' : ', no IR pairs');
    $('pose').textContent = s.pose.found ? s.pose.state + ' on ' + s.pose.markers + ' markers' : 'searching';
    $('error').textContent = s.compensation.available
        ? (s.compensation.error === null ? 'no RGB frame yet' : s.compensation.error.toFixed(1) + ' of 255')
        : 'off (not configured)';
    $('shown').textContent = s.shown ? s.shown.texture + ', specular ' + s.shown.specular.toFixed(2) +
        (s.shown.compensating ? '' : ', not compensated') + ' (frame ' + s.shown.since_frame + ')' : '-';
    $('appearance').textContent = s.appearance;
    $('rig').textContent = s.rig;
  } catch (e) { say('the appliance does not answer'); }
}

async function refreshView(name) {
  try {
    const reply = await api('thumbnails/' + name + '.png');
    if (!reply.ok) return;
    const img = $(name + '-view');
    const old = img.src;
    img.src = URL.createObjectURL(await reply.blob());
    if (old.startsWith('blob:')) URL.revokeObjectURL(old);
  } catch (e) { /* the status line says it */ }
}

loadTextures();
refreshStatus();
setInterval(refreshStatus, 500);
setInterval(() => { refreshView('projector'); refreshView('ir'); }, 300);
)js";

}  // namespace

std::string_view control_page_html() noexcept { return {kPage, sizeof kPage - 1}; }
std::string_view control_page_script() noexcept { return {kScript, sizeof kScript - 1}; }

}  // namespace fabmark::control
