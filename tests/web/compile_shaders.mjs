// Compiles every WGSL file in a folder with Dawn's Tint (the compiler Chromium uses, through
// the npm package `webgpu`) and prints every message; exits 1 if any module has an error.
// Usage: node compile_shaders.mjs FOLDER   (run on SwiftShader: VK_ICD_FILENAMES=...)
import { readdirSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { create, globals } from 'webgpu';

Object.assign(globalThis, globals);
const folder = process.argv[2];
const gpu = create([]);
const adapter = await gpu.requestAdapter();
if (!adapter) {
  console.error('Dawn found no WebGPU adapter (SwiftShader: VK_ICD_FILENAMES=/usr/lib/chromium/vk_swiftshader_icd.json)');
  process.exit(2);
}
const device = await adapter.requestDevice();
let errors = 0;
for (const name of readdirSync(folder).filter((n) => n.endsWith('.wgsl')).sort()) {
  const code = readFileSync(join(folder, name), 'utf8');
  device.pushErrorScope('validation');
  const module = device.createShaderModule({ code, label: name });
  const info = await module.getCompilationInfo();
  await device.popErrorScope();
  for (const m of info.messages) {
    console.log(`${name}:${m.lineNum}:${m.linePos}: ${m.type}: ${m.message}`);
    if (m.type === 'error') errors += 1;
  }
  console.log(`${name}: ${info.messages.filter((m) => m.type === 'error').length} errors`);
}
console.log(`${errors} errors`);
process.exit(errors === 0 ? 0 : 1);
