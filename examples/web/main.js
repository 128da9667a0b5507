// The page around tilelight's wasm build: sizes the canvas to the window, draws a frame per
// animation frame while fewer than two are in flight on the GPU, shows the frame time the GPU
// keeps, wires the controls, takes dropped glTF files (.glb, or .gltf with embedded data), and
// starts again on a new device when the old one is lost. Query parameters fix a run for tests:
// ?width=W&height=H&lights=N&seed=S&t=T (a fixed time freezes the animation).
import init, { App, max_lights } from './pkg/tilelight_web.js';

const params = new URLSearchParams(location.search);
const canvas = document.getElementById('canvas');
const status = document.getElementById('status');
const errorLine = document.getElementById('error');
const fixedTime = params.has('t') ? Number(params.get('t')) : null;
window.tilelight = { frames: 0, ready: false, error: null, recoveries: 0, frameMs: 0, gpuMs: null };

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
  const seed = Number(params.get('seed') ?? 1);
  let app;
  try {
    app = await App.create(canvas, lights, seed);
  } catch (e) {
    showMessage(`WebGPU is not usable here: ${e}`);
    return;
  }
  if (params.has('msaa')) {
    document.getElementById('msaa').value = params.get('msaa');
    app.set_msaa(Number(params.get('msaa')));
  }
  if (params.has('brdf')) {
    document.getElementById('brdf').value = params.get('brdf');
    app.set_brdf(params.get('brdf'));
  }
  if (params.has('classes')) {
    document.getElementById('classes').value = params.get('classes');
    app.set_classes(params.get('classes'));
  }
  if (params.has('shadows')) {
    document.getElementById('shadows').value = params.get('shadows');
    app.set_shadows(params.get('shadows'));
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
  control('classes', (el) => app.set_classes(el.value));
  control('shadows', (el) => app.set_shadows(el.value));
  control('view', (el) => app.set_view(el.value));
  control('markers', (el) => app.set_show_lights(el.checked));
  control('msaa', (el) => app.set_msaa(Number(el.value)));
  control('brdf', (el) => app.set_brdf(el.value));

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
      // A file is shaded with its own model, metallic-roughness.
      document.getElementById('brdf').value = 'pbr';
      errorLine.textContent = '';
      status.dataset.scene = name;
    } catch (e) {
      errorLine.textContent = `${name}: ${e}`;
    }
  };

  // A lost device (a driver reset, a GPU switch, a tab long in the background): a new app on
  // a new device, with the page's controls applied again. Frames wait meanwhile.
  let recovering = false;
  const recover = async (why) => {
    recovering = true;
    errorLine.textContent = `${why}: starting again on a new device`;
    try {
      const fresh = await App.create(canvas, Number(document.getElementById('lights').value) | 0, seed);
      fresh.set_shading(document.getElementById('shading').value);
      fresh.set_classes(document.getElementById('classes').value);
      fresh.set_shadows(document.getElementById('shadows').value);
      fresh.set_view(document.getElementById('view').value);
      fresh.set_show_lights(document.getElementById('markers').checked);
      fresh.set_msaa(Number(document.getElementById('msaa').value));
      fresh.set_brdf(document.getElementById('brdf').value);
      app = fresh;
      window.tilelight.recoveries += 1;
      errorLine.textContent = `recovered from a lost device (${why})`;
      recovering = false;
    } catch (e) {
      showMessage(`The GPU device was lost and no new one is available: ${e}`);
    }
  };
  window.tilelight.loseDevice = () => app.lose_device();

  let started = null;
  const frame = (now) => {
    started ??= now;
    let drawn = false;
    if (!recovering) {
      try {
        drawn = app.frame(fixedTime ?? (now - started) / 1000);
      } catch (e) {
        if (String(e).includes('device was lost')) {
          recover(String(e));
        } else {
          window.tilelight.error = String(e);
          errorLine.textContent = String(e);
        }
      }
    }
    if (drawn) {
      window.tilelight.frames += 1;
      // The frame time is the interval between frames the GPU finished.
      const frameMs = app.frame_ms();
      const gpuMs = app.gpu_total_ms();
      window.tilelight.frameMs = frameMs;
      window.tilelight.gpuMs = gpuMs ?? null;
      const pace = frameMs > 0 ? `frame ${frameMs.toFixed(1)} ms (${(1000 / frameMs).toFixed(1)} fps)` : 'frame time pending';
      const gpu = app.gpu_times();
      status.textContent = `${app.adapter()} · ${canvas.width}x${canvas.height} · ${pace}` +
        (gpu ? ` · ${gpu}` : app.has_gpu_timer() ? ' · GPU times pending' : ' · no GPU timestamps on this adapter');
    }
    requestAnimationFrame(frame);
  };
  window.tilelight.ready = true;
  requestAnimationFrame(frame);
}

main().catch((e) => { window.tilelight.error = String(e); showMessage(`tilelight failed to start: ${e}`); });
