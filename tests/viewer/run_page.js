// Runs the script of a shapekit.viewer page in Node against a recording stand-in for the DOM and
// WebGL 2, then prints what it did as JSON: the shader sources, every draw call with the
// matrices it used, the buffers it filled and the label's text. Usage: node run_page.js PAGE.
"use strict";
const fs = require("fs");
const vm = require("vm");

const page = fs.readFileSync(process.argv[2], "utf8");
const scripts = [...page.matchAll(/<script([^>]*)>([\s\S]*?)<\/script>/g)];
const json = scripts.find((m) => m[1].includes('id="shapekit-data"'))[2];
const code = scripts.find((m) => !m[1].includes("application/json"))[2];

const record = { shaders: [], draws: [], buffers: [], uniforms: {}, errors: [] };
const listeners = {};
const label = { textContent: "" }, extents = { textContent: "" };
const canvas = {
  width: 720, height: 480, clientWidth: 720, clientHeight: 480,
  addEventListener: (type, f) => { listeners[type] = f; },
  setPointerCapture: () => {},
  getContext: (kind) => (kind === "webgl2" ? gl : null),
};
const root = { querySelector: (s) => ({ canvas, ".label": label, ".extents": extents })[s] };
const document = {
  getElementById: (id) => (id === "shapekit-view" ? root : id === "shapekit-data" ? { textContent: json } : null),
};
let frames = [];
const constants = {};
const methods = {
  createShader: (type) => ({ type }),
  shaderSource: (shader, source) => { shader.source = source; },
  compileShader: (shader) => { record.shaders.push({ type: shader.type === constants.VERTEX_SHADER ? "vert" : "frag", source: shader.source }); },
  getShaderParameter: () => true,
  getProgramParameter: () => true,
  createProgram: () => ({ id: Object.keys(record.uniforms).length }),
  getUniformLocation: (program, name) => name,
  uniformMatrix4fv: (name, transpose, value) => { record.uniforms[name] = Array.from(value); },
  uniform3fv: (name, value) => { record.uniforms[name] = Array.from(value); },
  uniform1f: (name, value) => { record.uniforms[name] = value; },
  bufferData: (target, array) => { record.buffers.push({ kind: array.constructor.name, length: array.length }); },
  drawElements: (mode, count) => { record.draws.push({ mode: "triangles", count, view: record.uniforms.view, projection: record.uniforms.projection }); },
  drawArrays: (mode, first, count) => { record.draws.push({ mode: "points", count, view: record.uniforms.view, pointSize: record.uniforms.pointSize }); },
};
const gl = new Proxy({}, {
  get(target, name) {
    if (typeof name !== "string") return undefined;
    if (name in methods) return methods[name];
    if (/^[A-Z0-9_]+$/.test(name)) return (constants[name] ??= Object.keys(constants).length + 1);
    return () => ({});
  },
});
const context = {
  document, window: { devicePixelRatio: 1 }, atob: (s) => Buffer.from(s, "base64").toString("binary"),
  requestAnimationFrame: (f) => frames.push(f), Uint8Array, Int8Array, Uint32Array, Float32Array, Math, JSON,
  Number, Array, Object, Error, console,
};
function flush() { const now = frames; frames = []; now.forEach((f) => f()); }
vm.runInNewContext(code, context);
flush();
const events = [];
function drawn(name) { events.push({ name, draws: record.draws.length }); }
drawn("first frame");
const pointer = (type, x, y, extra) => listeners[type]({ clientX: x, clientY: y, button: 0, pointerId: 1, shiftKey: false, preventDefault() {}, ...extra });
pointer("pointerdown", 100, 100); pointer("pointermove", 160, 130); pointer("pointerup", 160, 130); flush(); drawn("turn");
pointer("pointerdown", 100, 100, { shiftKey: true }); pointer("pointermove", 140, 100, { shiftKey: true }); pointer("pointerup", 140, 100); flush(); drawn("pan");
listeners.wheel({ deltaY: -300, preventDefault() {} }); flush(); drawn("zoom");
listeners.dblclick({}); flush(); drawn("reset");
console.log(JSON.stringify({ ...record, events, label: label.textContent, extents: extents.textContent }));
