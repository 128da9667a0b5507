// The page around tilelight's wasm build: sizes the canvas to the window, runs one frame per
// animation frame, wires the controls, and takes dropped glTF files (.glb, or .gltf with
// embedded data). Query parameters fix a run for tests: ?width=W&height=H&lights=N&seed=S&t=T
// (a fixed time freezes the animation).
import init, { App, max_lights } from './pkg/tilelight_web.js';

const params = new URLSearchParams(location.search);
const canvas = document.getElementById('canvas');
const status = document.getElementById('status');
const errorLine = document.getElementById('error');
const fixedTime = params.has('t') ? Number(params.get('t')) : null;
window.tilelight = { frames: 0, ready: false, error: null };

function showMessage(text) {
  const message = document.getElementById('message');
  message.textContent = text;
  message.style.display = 'flex';
  document.getElementById('panel').style.display = 'none';
}

function canvasSize() {
  const scale = window.devicePixelRatio || 1;
  const width = Number(params.get('width')) || Math.max(1, Math.floor(canvas.clientWidth * scale));
  const height = Number(params.get('height')) || Math.max(1, Math.floor(canvas.clientHeight * scale));
  return [width, height];
}

async function main() {
  if (!navigator.gpu) {
    showMessage('This browser has no WebGPU (navigator.gpu is missing). tilelight needs a browser with WebGPU enabled, such as a current Chrome, Edge or Firefox.');
    return;
  }
  if (params.has('width')) {
    canvas.style.width = `${params.get('width')}px`;
    canvas.style.height = `${params.get('height')}px`;
  }
  [canvas.width, canvas.height] = canvasSize();
  await init();
  document.getElementById('lights').max = max_lights();
  const lights = Number(params.get('lights') ?? document.getElementById('lights').value);
  document.getElementById('lights').value = lights;
  let app;
  try {
    app = await App.create(canvas, lights, Number(params.get('seed') ?? 1));
  } catch (e) {
    showMessage(`WebGPU is not usable here: ${e}`);
    return;
  }
  if (params.has('markers')) {
    document.getElementById('markers').checked = params.get('markers') !== '0';
    app.set_show_lights(params.get('markers') !== '0');
  }
  const control = (id, apply) => document.getElementById(id).addEventListener('change', (event) => {
    try { apply(event.target); errorLine.textContent = ''; } catch (e) { errorLine.textContent = String(e); }
  });
  control('lights', (el) => app.set_light_count(Math.max(0, Math.min(max_lights(), Number(el.value) | 0))));
  control('shading', (el) => app.set_shading(el.value));
  control('view', (el) => app.set_view(el.value));
  control('markers', (el) => app.set_show_lights(el.checked));

  window.addEventListener('resize', () => {
    if (params.has('width')) return;
    [canvas.width, canvas.height] = canvasSize();
    app.resize(canvas.width, canvas.height);
  });
  window.addEventListener('dragover', (event) => event.preventDefault());
  window.addEventListener('drop', async (event) => {
    event.preventDefault();
    const file = event.dataTransfer.files[0];
    if (file) window.tilelight.loadFile(file.name, new Uint8Array(await file.arrayBuffer()));
  });
  window.tilelight.loadFile = (name, bytes) => {
    try {
      app.load_gltf(bytes);
      errorLine.textContent = '';
      status.dataset.scene = name;
    } catch (e) {
      errorLine.textContent = `${name}: ${e}`;
    }
  };

  let started = null;
  let last = null;
  let frameMs = 0;
  const frame = (now) => {
    started ??= now;
    let drawn = false;
    try {
      drawn = app.frame(fixedTime ?? (now - started) / 1000);
    } catch (e) {
      window.tilelight.error = String(e);
      errorLine.textContent = String(e);
    }
    // Frames count, and are timed, only when drawn.
    if (drawn) {
      if (last !== null) frameMs = frameMs === 0 ? now - last : 0.9 * frameMs + 0.1 * (now - last);
      last = now;
      window.tilelight.frames += 1;
      if (window.tilelight.frames % 10 === 1) {
        const gpu = app.gpu_times();
        status.textContent = `${app.adapter()} · ${canvas.width}x${canvas.height} · frame ${frameMs.toFixed(1)} ms (wall)` +
          (gpu ? ` · ${gpu}` : app.has_gpu_timer() ? ' · GPU times pending' : ' · no GPU timestamps on this adapter');
      }
    }
    requestAnimationFrame(frame);
  };
  window.tilelight.ready = true;
  requestAnimationFrame(frame);
}

main().catch((e) => { window.tilelight.error = String(e); showMessage(`tilelight failed to start: ${e}`); });
