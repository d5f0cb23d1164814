// The page script of shapekit.viewer: draws the items of the JSON block "shapekit-data" with
// WebGL 2 and turns the camera around them. Self-contained: no libraries, nothing fetched.
(function () {
  "use strict";
  const root = document.getElementById("shapekit-view");
  const canvas = root.querySelector("canvas");
  const data = JSON.parse(document.getElementById("shapekit-data").textContent);
  root.querySelector(".extents").textContent =
    "extents " + data.extents.map((x) => Number(x.toPrecision(4))).join(" x ");
  const gl = canvas.getContext("webgl2", { antialias: true });
  if (!gl) {
    root.querySelector(".label").textContent = "This browser has no WebGL 2: the view cannot be drawn.";
    return;
  }

  function decode(text, Type) {
    const bytes = Uint8Array.from(atob(text), (c) => c.charCodeAt(0));
    return new Type(bytes.buffer);
  }

  // Column-major 4x4 matrices, as WebGL takes them.
  function perspective(fovy, aspect, near, far) {
    const f = 1 / Math.tan(fovy / 2), d = near - far;
    return [f / aspect, 0, 0, 0, 0, f, 0, 0, 0, 0, (far + near) / d, -1, 0, 0, (2 * far * near) / d, 0];
  }
  function multiply(a, b) {
    const out = new Array(16).fill(0);
    for (let c = 0; c < 4; c++)
      for (let r = 0; r < 4; r++)
        for (let k = 0; k < 4; k++) out[4 * c + r] += a[4 * k + r] * b[4 * c + k];
    return out;
  }
  function orbit(yaw, pitch, distance, target) {
    // The world turned by yaw about y and pitch about x, then moved `distance` away.
    const cy = Math.cos(yaw), sy = Math.sin(yaw), cp = Math.cos(pitch), sp = Math.sin(pitch);
    const turn = [cy, sp * sy, -cp * sy, 0, 0, cp, sp, 0, sy, -sp * cy, cp * cy, 0, 0, 0, 0, 1];
    const shift = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -target[0], -target[1], -target[2], 1];
    const back = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, -distance, 1];
    return multiply(back, multiply(turn, shift));
  }

  function program(vertexSource, fragmentSource) {
    const p = gl.createProgram();
    for (const [type, source] of [[gl.VERTEX_SHADER, vertexSource], [gl.FRAGMENT_SHADER, fragmentSource]]) {
      const s = gl.createShader(type);
      gl.shaderSource(s, source);
      gl.compileShader(s);
      if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(s));
      gl.attachShader(p, s);
    }
    gl.bindAttribLocation(p, 0, "position");
    gl.bindAttribLocation(p, 1, "normal");
    gl.bindAttribLocation(p, 2, "color");
    gl.linkProgram(p);
    if (!gl.getProgramParameter(p, gl.LINK_STATUS)) throw new Error(gl.getProgramInfoLog(p));
    return p;
  }

  // A key light over the viewer's right shoulder and a dimmer fill from the left, in eye space;
  // faces seen from behind are lit as their front.
  const lighting = `
    vec3 shade(vec3 n, vec3 base) {
      vec3 key = normalize(vec3(0.4, 0.6, 1.0)), fill = normalize(vec3(-0.6, -0.2, 0.7));
      vec3 h = normalize(key + vec3(0.0, 0.0, 1.0));
      float d = 0.75 * max(dot(n, key), 0.0) + 0.3 * max(dot(n, fill), 0.0);
      float s = 0.15 * pow(max(dot(n, h), 0.0), 48.0);
      return base * (0.18 + d) + vec3(s);
    }`;
  const meshProgram = program(
    `#version 300 es
    in vec3 position; in vec3 normal;
    uniform mat4 view, projection;
    out vec3 eyeNormal;
    void main() {
      eyeNormal = mat3(view) * normal;
      gl_Position = projection * view * vec4(position, 1.0);
    }`,
    `#version 300 es
    precision highp float;
    in vec3 eyeNormal;
    uniform vec3 baseColor;
    out vec4 fragment;
    ${lighting}
    void main() {
      vec3 n = normalize(eyeNormal);
      if (!gl_FrontFacing) n = -n;
      fragment = vec4(shade(n, baseColor), 1.0);
    }`);
  const pointProgram = program(
    `#version 300 es
    in vec3 position; in vec3 normal; in vec3 color;
    uniform mat4 view, projection;
    uniform vec3 baseColor; uniform float pointSize, lit, colored;
    out vec3 pointColor;
    ${lighting}
    void main() {
      vec3 base = colored > 0.5 ? color : baseColor;
      vec3 n = normalize(mat3(view) * normal);
      pointColor = lit > 0.5 ? shade(n.z < 0.0 ? -n : n, base) : base;
      gl_Position = projection * view * vec4(position, 1.0);
      gl_PointSize = pointSize;
    }`,
    `#version 300 es
    precision highp float;
    in vec3 pointColor;
    out vec4 fragment;
    void main() {
      vec2 d = gl_PointCoord - vec2(0.5);
      if (dot(d, d) > 0.25) discard;
      fragment = vec4(pointColor, 1.0);
    }`);

  function buffer(location, array, size, type, normalized) {
    const b = gl.createBuffer();
    gl.bindBuffer(gl.ARRAY_BUFFER, b);
    gl.bufferData(gl.ARRAY_BUFFER, array, gl.STATIC_DRAW);
    gl.enableVertexAttribArray(location);
    gl.vertexAttribPointer(location, size, type, normalized, 0, 0);
  }
  const drawables = data.items.map((item) => {
    const vao = gl.createVertexArray();
    gl.bindVertexArray(vao);
    const positions = decode(item.positions, Float32Array);
    buffer(0, positions, 3, gl.FLOAT, false);
    if (item.normals) buffer(1, decode(item.normals, Int8Array), 3, gl.BYTE, true);
    if (item.colors) buffer(2, decode(item.colors, Uint8Array), 3, gl.UNSIGNED_BYTE, true);
    let count = positions.length / 3;
    if (item.indices) {
      const indices = decode(item.indices, Uint32Array);
      gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, gl.createBuffer());
      gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, indices, gl.STATIC_DRAW);
      count = indices.length;
    }
    gl.bindVertexArray(null);
    return { item, vao, count };
  });

  const start = { yaw: -0.6, pitch: 0.45, distance: 2.2, target: [0, 0, 0] };
  let camera = { ...start, target: [...start.target] };
  let queued = false;
  function draw() {
    queued = false;
    const ratio = window.devicePixelRatio || 1;
    const w = Math.round(canvas.clientWidth * ratio) || canvas.width, h = Math.round(canvas.clientHeight * ratio) || canvas.height;
    if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; }
    gl.viewport(0, 0, w, h);
    gl.clearColor(1, 1, 1, 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    gl.enable(gl.DEPTH_TEST);
    const view = orbit(camera.yaw, camera.pitch, camera.distance, camera.target);
    const projection = perspective(0.6, w / h, camera.distance / 100, camera.distance + 4);
    for (const { item, vao, count } of drawables) {
      const points = item.kind === "points";
      const p = points ? pointProgram : meshProgram;
      gl.useProgram(p);
      gl.uniformMatrix4fv(gl.getUniformLocation(p, "view"), false, view);
      gl.uniformMatrix4fv(gl.getUniformLocation(p, "projection"), false, projection);
      gl.uniform3fv(gl.getUniformLocation(p, "baseColor"), item.color);
      gl.bindVertexArray(vao);
      if (points) {
        gl.uniform1f(gl.getUniformLocation(p, "pointSize"), data.pointSize * ratio);
        gl.uniform1f(gl.getUniformLocation(p, "lit"), item.normals ? 1 : 0);
        gl.uniform1f(gl.getUniformLocation(p, "colored"), item.colors ? 1 : 0);
        if (!item.normals) gl.vertexAttrib3f(1, 0, 0, 1);
        if (!item.colors) gl.vertexAttrib3f(2, 1, 1, 1);
        gl.drawArrays(gl.POINTS, 0, count);
      } else {
        gl.drawElements(gl.TRIANGLES, count, gl.UNSIGNED_INT, 0);
      }
    }
    gl.bindVertexArray(null);
  }
  function redraw() {
    if (!queued) { queued = true; requestAnimationFrame(draw); }
  }

  let drag = null;
  canvas.addEventListener("contextmenu", (e) => e.preventDefault());
  canvas.addEventListener("pointerdown", (e) => {
    drag = { x: e.clientX, y: e.clientY, pan: e.shiftKey || e.button === 2 };
    canvas.setPointerCapture(e.pointerId);
  });
  canvas.addEventListener("pointerup", () => { drag = null; });
  canvas.addEventListener("pointermove", (e) => {
    if (!drag) return;
    const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
    drag.x = e.clientX; drag.y = e.clientY;
    if (drag.pan) {
      // Move the target in the view plane: the inverse of the orbit's turn applied to (dx, dy).
      const s = (camera.distance * 0.9) / canvas.clientHeight;
      const cy = Math.cos(camera.yaw), sy = Math.sin(camera.yaw), cp = Math.cos(camera.pitch), sp = Math.sin(camera.pitch);
      const right = [cy, 0, sy], up = [sp * sy, cp, -sp * cy];
      for (let k = 0; k < 3; k++) camera.target[k] -= s * (dx * right[k] - dy * up[k]);
    } else {
      camera.yaw += dx * 0.01;
      camera.pitch = Math.max(-1.55, Math.min(1.55, camera.pitch + dy * 0.01));
    }
    redraw();
  });
  canvas.addEventListener("wheel", (e) => {
    e.preventDefault();
    camera.distance = Math.max(0.05, Math.min(50, camera.distance * Math.exp(e.deltaY * 0.001)));
    redraw();
  }, { passive: false });
  canvas.addEventListener("dblclick", () => { camera = { ...start, target: [...start.target] }; redraw(); });
  redraw();
})();
