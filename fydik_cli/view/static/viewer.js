// The fydik viewer's page: the structure on a canvas (WebGL for large scenes, 2D canvas for
// small ones or where WebGL is missing), a time line with play/pause and speed, colours with a
// fixed scale, hover and click on elements, time histories, energies, sweep cases, and a live
// mode that follows a run. Frames come in blocks of binary float32 from the server (or from
// the data embedded by `fydik view --html`); nothing is loaded up front but the structure.
"use strict";
(function () {
  const $ = (id) => document.getElementById(id);
  const EMBEDDED = window.FYDIK_EMBEDDED || null;
  const BLOCK_BYTES = 4 << 20;          // one frame request: about this much
  const CACHE_BYTES = 512 << 20;        // frames kept in memory, the oldest dropped past it
  const GL_FROM = 2000;                 // springs from which the structure is drawn with WebGL

  // --- where the data comes from -------------------------------------------------------
  function sizeOf(meta, name) {
    const dim = meta.variables[name];
    return dim === "point" ? meta.points.count : dim === "spring" ? meta.springs.count : meta.rotational.count;
  }

  class ServerApi {
    constructor() { this.case = null; }
    url(path, params) {
      const q = new URLSearchParams(params || {});
      if (this.case !== null) q.set("case", this.case);
      return `${path}?${q}`;
    }
    async json(path, params) {
      for (;;) {
        const answer = await fetch(this.url(path, params));
        if (answer.status === 503) { await sleep(300); continue; }   // the file is not there yet, or mid-write
        const body = await answer.json();
        if (!answer.ok) throw new Error(body.error || answer.statusText);
        return body;
      }
    }
    meta(light) { return this.json("api/meta", light ? { light: 1 } : {}); }
    scale(name) { return this.json("api/scale", { var: name }).then((s) => s.top); }
    history(kind, index) { return this.json("api/history", { kind, index }); }
    energy() { return this.json("api/energy"); }
    sweep() { return this.json("api/sweep"); }
    async frames(meta, names, start, stop) {
      const answer = await fetch(this.url("api/frames", { start, stop, vars: names.join(",") }));
      if (!answer.ok) throw new Error(`frames ${start}..${stop}: ${answer.status}`);
      const all = new Float32Array(await answer.arrayBuffer());
      const count = Number(answer.headers.get("X-Frames"));
      const sizes = names.map((n) => sizeOf(meta, n)), width = sizes.reduce((a, b) => a + b, 0);
      const out = {};
      names.forEach((name, k) => {
        const offset = sizes.slice(0, k).reduce((a, b) => a + b, 0), size = sizes[k];
        const values = new Float32Array(count * size);
        for (let f = 0; f < count; f++) values.set(all.subarray(f * width + offset, f * width + offset + size), f * size);
        out[name] = values;
      });
      return { start, count, data: out };
    }
    live(onState) {
      const scheme = location.protocol === "https:" ? "wss:" : "ws:";
      const socket = new WebSocket(`${scheme}//${location.host}${location.pathname.replace(/[^/]*$/, "")}api/live`);
      socket.onmessage = (event) => onState(JSON.parse(event.data));
      socket.onclose = () => setTimeout(() => this.live(onState), 1000);
    }
  }

  class EmbeddedApi {  // `fydik view --html`: the same questions, answered from the page itself
    constructor(data) {
      this.data = data;
      this.values = {};
      for (const [name, text] of Object.entries(data.frames)) {
        const bytes = Uint8Array.from(atob(text), (c) => c.charCodeAt(0));
        this.values[name] = new Float32Array(bytes.buffer);
      }
    }
    async meta() { return this.data.meta; }
    async energy() { return this.data.energy; }
    async sweep() { return null; }
    async scale(name) {
      let top = 0;
      for (const v of this.values[name]) if (Number.isFinite(v)) top = Math.max(top, Math.abs(v));
      return top > 0 ? top : 1;
    }
    async frames(meta, names, start, stop) {
      const data = {};
      for (const name of names) {
        const size = sizeOf(meta, name);
        data[name] = this.values[name].slice(start * size, stop * size);
      }
      return { start, count: stop - start, data };
    }
    async history(kind, index) {
      const meta = this.data.meta, dim = { point: "point", spring: "spring", rotational: "rotational_spring" }[kind];
      const ids = kind === "point" ? meta.points.ids : kind === "spring" ? meta.springs.ids : meta.rotational.ids;
      const series = {};
      for (const [name, d] of Object.entries(meta.variables)) {
        if (d !== dim || !this.values[name]) continue;
        const size = sizeOf(meta, name), v = this.values[name], out = [];
        for (let f = 0; f < meta.frames; f++) out.push(v[f * size + index]);
        const units = meta.units[name];
        series[name] = { label: name.replace(/_/g, " ") + (units ? ` (${units})` : ""), values: out };
      }
      return { kind, index, id: ids[index], time: meta.time, series };
    }
    live() {}
  }

  const sleep = (ms) => new Promise((done) => setTimeout(done, ms));

  // --- state -------------------------------------------------------------------------
  const api = EMBEDDED ? new EmbeddedApi(EMBEDDED) : new ServerApi();
  const view = {
    meta: null, frame: 0, color: "none", broken: "mark", magnify: 1, playing: false, fps: 30,
    position: 0, top: 1, blocks: new Map(), pending: new Map(), bytes: 0, generation: 0,
    bounds: null, hover: null, chosen: null, drawn: 0, drawnFrame: -1, renderer: null, xy: null,
  };
  window.fydik = view;  // for the browser tests and for the curious

  function frameNames() {
    const m = view.meta, names = ["x", "y"], color = m.colors[view.color];
    if (color) names.push(color.variable);
    if (m.damage.spring && !names.includes("spring_damage")) names.push("spring_damage");
    if (view.color === "damage" && m.damage.rotational) names.push("rotational_damage");
    return names;
  }

  function blockFrames() {
    const m = view.meta, bytes = frameNames().reduce((a, n) => a + 4 * sizeOf(m, n), 0);
    return Math.max(1, Math.min(64, Math.floor(BLOCK_BYTES / bytes)));
  }

  function cached(frame) {
    const b = blockFrames(), start = frame - (frame % b), block = view.blocks.get(start);
    if (!block || frame - start >= block.count) return null;
    view.blocks.delete(start); view.blocks.set(start, block);  // most recently used last
    const out = {};
    for (const name of block.names) {
      const size = sizeOf(view.meta, name), k = frame - start;
      out[name] = block.data[name].subarray(k * size, (k + 1) * size);
    }
    return out;
  }

  function load(frame) {  // the block holding `frame`, asked for once
    const b = blockFrames(), start = frame - (frame % b), stop = Math.min(view.meta.frames, start + b);
    const have = view.blocks.get(start);
    if ((have && have.count >= stop - start) || view.pending.has(start) || start >= view.meta.frames) return;
    const names = frameNames(), generation = view.generation;
    const asked = api.frames(view.meta, names, start, stop).then((block) => {
      view.pending.delete(start);
      if (generation !== view.generation || names.join() !== frameNames().join()) return;
      block.names = names;
      block.bytes = names.reduce((a, n) => a + block.data[n].byteLength, 0);
      const old = view.blocks.get(start);
      if (old) view.bytes -= old.bytes;
      view.blocks.set(start, block);
      view.bytes += block.bytes;
      for (const [key, kept] of view.blocks) {  // drop the least recently used past the budget
        if (view.bytes <= CACHE_BYTES) break;
        view.blocks.delete(key); view.bytes -= kept.bytes;
      }
      if (frame === view.frame || (start <= view.frame && view.frame < start + block.count)) draw();
    }).catch((error) => { view.pending.delete(start); message(String(error)); });
    view.pending.set(start, asked);
  }

  function forget() { view.blocks.clear(); view.pending.clear(); view.bytes = 0; view.generation++; }

  // --- drawing -----------------------------------------------------------------------
  function positions(values) {  // displayed positions: initial + magnify × displacement
    const m = view.meta, n = m.points.count, out = view.xy && view.xy.length === 2 * n ? view.xy : new Float32Array(2 * n);
    const s = view.magnify, x0 = m.points.x0, y0 = m.points.y0;
    for (let i = 0; i < n; i++) {
      out[2 * i] = x0[i] + s * (values.x[i] - x0[i]);
      out[2 * i + 1] = y0[i] + s * (values.y[i] - y0[i]);
    }
    view.xy = out;
    return out;
  }

  function fit(xy) {  // world → screen: the view only grows, so the structure does not jump
    let [xa, xb, ya, yb] = view.bounds || [Infinity, -Infinity, Infinity, -Infinity];
    for (let i = 0; i < xy.length; i += 2) {
      const x = xy[i], y = xy[i + 1];
      if (!Number.isFinite(x) || !Number.isFinite(y)) continue;
      if (x < xa) xa = x; if (x > xb) xb = x; if (y < ya) ya = y; if (y > yb) yb = y;
    }
    view.bounds = [xa, xb, ya, yb];
    const canvas = $("structure"), w = canvas.width, h = canvas.height, pad = 0.06;
    const spanx = Math.max(xb - xa, 1e-12), spany = Math.max(yb - ya, 1e-12);
    const span = Math.max(spanx, spany);
    const scale = Math.min(w / (spanx + 2 * pad * span), h / (spany + 2 * pad * span));
    return { scale, ox: w / 2 - scale * (xa + xb) / 2, oy: h / 2 + scale * (ya + yb) / 2 };
  }

  function rgb(lut, value, lo, hi) {
    const k = Math.max(0, Math.min(255, Math.round(255 * (value - lo) / (hi - lo))));
    return Number.isFinite(value) ? lut[k] : [142, 142, 142];
  }

  function range() {
    const c = view.meta.colors[view.color];
    if (!c) return [0, 1];
    return c.signed ? [-view.top, view.top] : [0, 1];
  }

  function lut() { return view.meta.colormaps[view.color === "damage" ? "damage" : "diverging"]; }

  class Canvas2D {
    constructor(canvas) { this.canvas = canvas; this.ctx = canvas.getContext("2d"); this.kind = "2d"; }
    draw(xy, values, t) {
      const { ctx, canvas } = this, m = view.meta, springs = m.springs.points, ns = m.springs.count;
      ctx.clearRect(0, 0, canvas.width, canvas.height);
      const X = (i) => t.ox + t.scale * xy[2 * i], Y = (i) => t.oy - t.scale * xy[2 * i + 1];
      const color = m.colors[view.color], spring = color && color.kind === "spring" ? values[color.variable] : null;
      const damage = values.spring_damage, [lo, hi] = range(), map = lut();
      const width = ns < 200 ? 2.2 : ns < 3000 ? 1.3 : 0.6;
      const buckets = new Map(), broken = [];
      for (let s = 0; s < ns; s++) {
        if (damage && damage[s] >= 1) { broken.push(s); continue; }
        const key = spring ? rgb(map, spring[s], lo, hi).join() : "64,64,64";
        if (!buckets.has(key)) buckets.set(key, []);
        buckets.get(key).push(s);
      }
      ctx.lineCap = "round"; ctx.lineWidth = width;
      for (const [key, list] of buckets) {
        ctx.strokeStyle = `rgb(${key})`; ctx.beginPath();
        for (const s of list) { const i = springs[2 * s], j = springs[2 * s + 1]; ctx.moveTo(X(i), Y(i)); ctx.lineTo(X(j), Y(j)); }
        ctx.stroke();
      }
      if (view.broken === "mark" && broken.length) {
        ctx.save(); ctx.setLineDash([4, 4]); ctx.strokeStyle = "rgba(140,140,140,0.7)"; ctx.lineWidth = Math.max(0.6, width / 2);
        ctx.beginPath();
        for (const s of broken) { const i = springs[2 * s], j = springs[2 * s + 1]; ctx.moveTo(X(i), Y(i)); ctx.lineTo(X(j), Y(j)); }
        ctx.stroke(); ctx.restore();
      }
      const n = m.points.count, dot = Math.min(4, Math.max(1, 60 / Math.sqrt(n)));
      if (n <= 20000) {
        ctx.fillStyle = "#111"; ctx.beginPath();
        for (let i = 0; i < n; i++) { ctx.moveTo(X(i) + dot, Y(i)); ctx.arc(X(i), Y(i), dot, 0, 2 * Math.PI); }
        ctx.fill();
      }
      drawJoints(ctx, X, Y, values, dot);
    }
  }

  const packedLuts = new Map();
  function packed(map) {  // a colour map as the 32-bit RGBA pixels of an ImageData (little-endian)
    if (!packedLuts.has(map)) packedLuts.set(map, Uint32Array.from(map, ([r, g, b]) => (0xff000000 | (b << 16) | (g << 8) | r) >>> 0));
    return packedLuts.get(map);
  }

  class Raster {  // large scenes without a GPU: one-pixel lines written straight into an ImageData
    constructor(canvas) { this.canvas = canvas; this.ctx = canvas.getContext("2d"); this.kind = "raster"; this.image = null; }
    draw(xy, values, t) {
      const { canvas, ctx } = this, w = canvas.width, h = canvas.height;
      if (!this.image || this.image.width !== w || this.image.height !== h) {
        this.image = ctx.createImageData(w, h); this.pixels = new Uint32Array(this.image.data.buffer);
      }
      const px = this.pixels, m = view.meta, ns = m.springs.count, np = m.points.count;
      if (!m.springs.indices) m.springs.indices = Int32Array.from(m.springs.points);
      const sp = m.springs.indices;
      if (!this.sx || this.sx.length !== np) { this.sx = new Float32Array(np); this.sy = new Float32Array(np); }
      const sx = this.sx, sy = this.sy, scale = t.scale, ox = t.ox, oy = t.oy;
      for (let i = 0; i < np; i++) { sx[i] = ox + scale * xy[2 * i]; sy[i] = oy - scale * xy[2 * i + 1]; }  // once a point
      px.fill(0xffffffff);
      const color = m.colors[view.color], spring = color && color.kind === "spring" ? values[color.variable] : null;
      const damage = values.spring_damage, [lo, hi] = range(), colors = packed(lut()), k = 255 / (hi - lo);
      const plain = 0xff404040, grey = 0xff8c8c8c, dashed = view.broken === "mark", far = 4 * (w + h);
      const thick = ns * 40 < w * h;  // two-pixel lines where the springs leave room for them
      for (let s = 0; s < ns; s++) {
        const broken = damage ? damage[s] >= 1 : false;
        if (broken && !dashed) continue;
        let c = plain;
        if (broken) c = grey;
        else if (spring) { const v = spring[s]; c = v === v ? colors[Math.max(0, Math.min(255, Math.round((v - lo) * k)))] : grey; }
        const i = sp[2 * s], j = sp[2 * s + 1];
        const x0 = sx[i], y0 = sy[i], x1 = sx[j], y1 = sy[j];
        const n = Math.ceil(Math.max(Math.abs(x1 - x0), Math.abs(y1 - y0))) || 1;
        if (!(n < far)) continue;  // not finite, or far off the canvas
        const dx = (x1 - x0) / n, dy = (y1 - y0) / n;
        for (let q = 0; q <= n; q++) {
          if (broken && (q & 4)) continue;  // dashes of 4 pixels
          const X = Math.floor(x0 + q * dx), Y = Math.floor(y0 + q * dy);
          if (X >= 0 && X < w - 1 && Y >= 0 && Y < h - 1) {
            const at = Y * w + X;
            px[at] = c;
            if (thick) { px[at + 1] = c; px[at + w] = c; }
          }
        }
      }
      ctx.putImageData(this.image, 0, 0);
    }
  }

  function hardwareWebGL() {  // a software WebGL (SwiftShader, llvmpipe) draws 10^5 lines slower than Raster
    const gl = document.createElement("canvas").getContext("webgl");
    if (!gl) return false;
    const info = gl.getExtension("WEBGL_debug_renderer_info");
    const name = info ? String(gl.getParameter(info.UNMASKED_RENDERER_WEBGL)) : "";
    return !/swiftshader|llvmpipe|software/i.test(name);
  }

  class WebGL {
    constructor(canvas) {
      const gl = canvas.getContext("webgl", { antialias: false, preserveDrawingBuffer: true });
      if (!gl) throw new Error("no WebGL");
      this.gl = gl; this.canvas = canvas; this.kind = "webgl";
      const vs = `attribute vec2 pos; attribute float value; attribute float broken;
        uniform vec4 xf; varying float v; varying float b;
        void main() { v = value; b = broken;
          gl_Position = vec4(2.0 * (xf.z + xf.x * pos.x) / xf.w - 1.0, 1.0 - 2.0 * (xf.y - xf.x * pos.y) / %H%, 0, 1); }`;
      const fs = `precision mediump float; varying float v; varying float b;
        uniform sampler2D lut; uniform vec3 range; uniform float dash;
        void main() {
          if (b > 0.5) { if (dash < 0.5 || mod(gl_FragCoord.x + gl_FragCoord.y, 8.0) < 4.0) discard;
                         gl_FragColor = vec4(0.55, 0.55, 0.55, 0.7); return; }
          if (range.z < 0.5) { gl_FragColor = vec4(0.25, 0.25, 0.25, 1.0); return; }
          gl_FragColor = texture2D(lut, vec2(clamp((v - range.x) / (range.y - range.x), 0.0, 1.0), 0.5)); }`;
      this.vs = vs; this.fs = fs;
      this.program = null; this.height = -1;
      this.buffers = { pos: gl.createBuffer(), value: gl.createBuffer(), broken: gl.createBuffer() };
      this.texture = gl.createTexture(); this.lutOf = null;
      this.arrays = null;
    }
    compile() {  // the canvas height goes into the shader (so the y axis is flipped in one place)
      const gl = this.gl, program = gl.createProgram();
      for (const [type, text] of [[gl.VERTEX_SHADER, this.vs.replace("%H%", `${this.canvas.height}.0`)], [gl.FRAGMENT_SHADER, this.fs]]) {
        const shader = gl.createShader(type); gl.shaderSource(shader, text); gl.compileShader(shader);
        if (!gl.getShaderParameter(shader, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(shader));
        gl.attachShader(program, shader);
      }
      gl.linkProgram(program);
      if (this.program) gl.deleteProgram(this.program);
      this.program = program; this.height = this.canvas.height;
    }
    setLut(map) {
      if (this.lutOf === map) return;
      const gl = this.gl, bytes = new Uint8Array(256 * 4);
      map.forEach((c, k) => bytes.set([c[0], c[1], c[2], 255], 4 * k));
      gl.bindTexture(gl.TEXTURE_2D, this.texture);
      gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA, 256, 1, 0, gl.RGBA, gl.UNSIGNED_BYTE, bytes);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
      this.lutOf = map;
    }
    draw(xy, values, t) {
      const gl = this.gl, m = view.meta, ns = m.springs.count, sp = m.springs.points;
      if (this.height !== this.canvas.height) this.compile();
      if (!this.arrays || this.arrays.pos.length !== 4 * ns)
        this.arrays = { pos: new Float32Array(4 * ns), value: new Float32Array(2 * ns), broken: new Float32Array(2 * ns) };
      const { pos, value, broken } = this.arrays;
      const color = m.colors[view.color], spring = color && color.kind === "spring" ? values[color.variable] : null;
      const damage = values.spring_damage, hide = view.broken === "hide";
      for (let s = 0; s < ns; s++) {
        const i = sp[2 * s], j = sp[2 * s + 1];
        pos[4 * s] = xy[2 * i]; pos[4 * s + 1] = xy[2 * i + 1]; pos[4 * s + 2] = xy[2 * j]; pos[4 * s + 3] = xy[2 * j + 1];
        const v = spring ? spring[s] : 0, b = damage && damage[s] >= 1 ? 1 : 0;
        value[2 * s] = value[2 * s + 1] = v;
        broken[2 * s] = broken[2 * s + 1] = b;
      }
      gl.viewport(0, 0, this.canvas.width, this.canvas.height);
      gl.clearColor(1, 1, 1, 1); gl.clear(gl.COLOR_BUFFER_BIT);
      gl.enable(gl.BLEND); gl.blendFunc(gl.SRC_ALPHA, gl.ONE_MINUS_SRC_ALPHA);
      gl.useProgram(this.program);
      for (const [name, size] of [["pos", 2], ["value", 1], ["broken", 1]]) {
        const at = gl.getAttribLocation(this.program, name);
        gl.bindBuffer(gl.ARRAY_BUFFER, this.buffers[name]);
        gl.bufferData(gl.ARRAY_BUFFER, this.arrays[name], gl.DYNAMIC_DRAW);
        gl.enableVertexAttribArray(at); gl.vertexAttribPointer(at, size, gl.FLOAT, false, 0, 0);
      }
      this.setLut(lut());
      const [lo, hi] = range();
      gl.uniform4f(gl.getUniformLocation(this.program, "xf"), t.scale, t.oy, t.ox, this.canvas.width);
      gl.uniform3f(gl.getUniformLocation(this.program, "range"), lo, hi, spring ? 1 : 0);
      gl.uniform1f(gl.getUniformLocation(this.program, "dash"), hide ? 0 : 1);
      gl.uniform1i(gl.getUniformLocation(this.program, "lut"), 0);
      gl.drawArrays(gl.LINES, 0, 2 * ns);
    }
  }

  function drawJoints(ctx, X, Y, values, dot) {  // rotational springs coloured by moment (or by damage)
    const m = view.meta, rot = m.rotational.points, nr = m.rotational.count;
    const byMoment = view.color === "moment", byDamage = view.color === "damage" && values.rotational_damage;
    if (!nr || (!byMoment && !byDamage)) return;
    const v = byMoment ? values.moment : values.rotational_damage, [lo, hi] = range(), map = lut();
    const order = [...Array(nr).keys()].filter((r) => byMoment || v[r] > 0).sort((a, b) => Math.abs(v[a]) - Math.abs(v[b]));
    for (const r of order) {
      if (byDamage && view.broken === "hide" && v[r] >= 1) continue;
      const j = rot[3 * r + 1], c = rgb(map, v[r], lo, hi);
      ctx.fillStyle = `rgb(${c.join()})`; ctx.strokeStyle = "#222"; ctx.lineWidth = 0.5;
      ctx.beginPath(); ctx.arc(X(j), Y(j), 2 * dot + 2, 0, 2 * Math.PI); ctx.fill(); ctx.stroke();
    }
  }

  function drawOverlay(xy, values, t) {  // supports, loads, breaks, the element under the mouse
    const canvas = $("overlay"), ctx = canvas.getContext("2d"), m = view.meta;
    ctx.clearRect(0, 0, canvas.width, canvas.height);
    const X = (i) => t.ox + t.scale * xy[2 * i], Y = (i) => t.oy - t.scale * xy[2 * i + 1];
    const dot = Math.min(4, Math.max(1, 60 / Math.sqrt(m.points.count)));
    if (view.renderer.kind !== "2d") {
      if (m.points.count <= 5000) {
        ctx.fillStyle = "#111"; ctx.beginPath();
        for (let i = 0; i < m.points.count; i++) { ctx.moveTo(X(i) + dot, Y(i)); ctx.arc(X(i), Y(i), dot, 0, 2 * Math.PI); }
        ctx.fill();
      }
      drawJoints(ctx, X, Y, values, dot);
    }
    const size = 2 * dot + 4;
    for (const [kind, points] of Object.entries(m.supports)) {  // one path per kind of support
      ctx.beginPath();
      for (const i of points) {
        const x = X(i), y = Y(i);
        if (kind === "fixed") { ctx.rect(x - size, y - size, 2 * size, 2 * size); }
        else if (kind === "prescribed") {
          ctx.moveTo(x, y - size - 1); ctx.lineTo(x + size + 1, y); ctx.lineTo(x, y + size + 1); ctx.lineTo(x - size - 1, y); ctx.closePath();
        } else { ctx.moveTo(x, y); ctx.lineTo(x + size + 2, y + 2 * size + 2); ctx.lineTo(x - size - 2, y + 2 * size + 2); ctx.closePath(); }
      }
      ctx.fillStyle = { fixed: "#1a1a1a", prescribed: "#e08a00" }[kind] || "white";
      ctx.fill();
      if (kind === "partly fixed") { ctx.strokeStyle = "#1a1a1a"; ctx.lineWidth = 1; ctx.stroke(); }
    }
    const loads = m.loads, top = Math.max(1e-300, ...loads.points.map((_, k) => Math.hypot(loads.fx[k], loads.fy[k])));
    ctx.strokeStyle = ctx.fillStyle = "#0a7d32"; ctx.lineWidth = 1.6;
    loads.points.forEach((i, k) => {  // an arrow ending at the point, its length by the force
      const f = Math.hypot(loads.fx[k], loads.fy[k]);
      if (!(f > 0)) return;
      const len = 14 + 26 * f / top, ux = loads.fx[k] / f, uy = -loads.fy[k] / f, x = X(i), y = Y(i);
      ctx.beginPath(); ctx.moveTo(x - ux * len, y - uy * len); ctx.lineTo(x, y); ctx.stroke();
      ctx.beginPath(); ctx.moveTo(x, y); ctx.lineTo(x - ux * 7 - uy * 4, y - uy * 7 + ux * 4);
      ctx.lineTo(x - ux * 7 + uy * 4, y - uy * 7 - ux * 4); ctx.closePath(); ctx.fill();
    });
    const now = m.time[view.frame] ?? 0, sp = m.springs.points, rot = m.rotational.points;
    ctx.strokeStyle = "#d62020"; ctx.lineWidth = 1.8;
    for (const [time, type, e] of m.breaks) {
      if (time > now * (1 + 1e-12) + 1e-300) continue;
      const x = type === 0 ? (X(sp[2 * e]) + X(sp[2 * e + 1])) / 2 : X(rot[3 * e + 1]);
      const y = type === 0 ? (Y(sp[2 * e]) + Y(sp[2 * e + 1])) / 2 : Y(rot[3 * e + 1]);
      ctx.beginPath(); ctx.moveTo(x - 4, y - 4); ctx.lineTo(x + 4, y + 4); ctx.moveTo(x + 4, y - 4); ctx.lineTo(x - 4, y + 4); ctx.stroke();
    }
    for (const [element, style] of [[view.chosen, "#ff9800"], [view.hover, "#00a0ff"]]) {
      if (!element) continue;
      ctx.strokeStyle = style; ctx.lineWidth = 4; ctx.beginPath();
      if (element.kind === "spring") { const i = sp[2 * element.index], j = sp[2 * element.index + 1]; ctx.moveTo(X(i), Y(i)); ctx.lineTo(X(j), Y(j)); }
      else { const i = element.kind === "point" ? element.index : rot[3 * element.index + 1]; ctx.arc(X(i), Y(i), size + 3, 0, 2 * Math.PI); }
      ctx.stroke();
    }
  }

  function draw() {
    const m = view.meta;
    if (!m || m.frames === 0) return;
    const values = cached(view.frame);
    load(view.frame);
    if (!values) return;  // drawn when its block arrives
    const began = performance.now();
    const xy = positions(values), t = fit(xy);
    view.transform = t; view.values = values;
    view.renderer.draw(xy, values, t);
    drawOverlay(xy, values, t);
    view.drawn++; view.drawnFrame = view.frame; view.drawTime = performance.now() - began;
    $("clock").textContent = `t = ${(m.time[view.frame] ?? 0).toPrecision(6)} s`;
    if (view.hover) tip(view.hover);
  }

  function resize() {
    const wrap = $("wrap"), ratio = window.devicePixelRatio || 1;
    for (const id of ["structure", "overlay"]) {
      const c = $(id); c.width = Math.round(wrap.clientWidth * ratio); c.height = Math.round(wrap.clientHeight * ratio);
    }
    const marks = $("marks"); marks.width = marks.clientWidth;
    drawMarks(); draw();
  }

  function chooseRenderer(m) {  // small scenes: 2D canvas; large ones: WebGL on a GPU, else Raster (?renderer= overrides)
    const asked = new URLSearchParams(location.search).get("renderer"), canvas = $("structure");
    const kind = asked || (m.springs.count < GL_FROM ? "2d" : hardwareWebGL() ? "webgl" : "raster");
    if (kind === "webgl") {
      try { return new WebGL(canvas); } catch (error) { return new Raster(canvas); }
    }
    return kind === "raster" ? new Raster(canvas) : new Canvas2D(canvas);
  }

  // --- colour bar and time line --------------------------------------------------------
  function drawBar() {
    const m = view.meta, color = m.colors[view.color], bar = $("bar"), ctx = bar.getContext("2d");
    $("colorbar").style.visibility = color ? "visible" : "hidden";
    if (!color) return;
    const map = lut();
    for (let k = 0; k < bar.width; k++) {
      const c = map[Math.round(255 * k / (bar.width - 1))]; ctx.fillStyle = `rgb(${c.join()})`; ctx.fillRect(k, 0, 1, bar.height);
    }
    const [lo, hi] = range();
    $("bar-lo").textContent = lo.toPrecision(3); $("bar-hi").textContent = hi.toPrecision(3);
    $("bar-label").textContent = `${color.label}${color.units ? ` (${color.units})` : ""}`;
  }

  function drawMarks() {  // break events along the time line
    const m = view.meta, marks = $("marks"), ctx = marks.getContext("2d");
    ctx.clearRect(0, 0, marks.width, marks.height);
    if (!m || m.frames < 2) return;
    const t0 = m.time[0], t1 = m.time[m.frames - 1];
    ctx.fillStyle = "#d62020";
    for (const [time] of m.breaks) {
      const x = Math.round((marks.width - 1) * (time - t0) / Math.max(t1 - t0, 1e-300));
      ctx.fillRect(x, 0, 1, marks.height);
    }
  }

  async function rescale() {
    const color = view.meta.colors[view.color];
    view.top = color && color.signed ? await api.scale(color.variable) : 1;
    drawBar(); draw();
  }

  // --- playing -------------------------------------------------------------------------
  let last = null;
  function tick(now) {
    if (!view.playing) { last = null; return; }
    const m = view.meta;
    if (last !== null) view.position += view.fps * (now - last) / 1000;
    last = now;
    let frame = Math.floor(view.position);
    if (frame >= m.frames) {
      if (view.live && $("follow").checked) { frame = m.frames - 1; view.position = frame; }
      else { frame = 0; view.position = 0; }
    }
    for (let k = 1; k <= 2; k++) load(Math.min(m.frames - 1, frame + k * blockFrames()));  // read ahead
    if (frame !== view.frame && cached(frame)) setFrame(frame);
    else if (frame !== view.frame) view.position = Math.max(view.frame, Math.min(view.position, frame));  // wait for it
    requestAnimationFrame(tick);
  }

  function setFrame(frame) {
    view.frame = Math.max(0, Math.min(view.meta.frames - 1, frame));
    $("slider").value = view.frame;
    draw();
  }

  function play(on) {
    view.playing = on;
    $("play").innerHTML = on ? "&#10074;&#10074;" : "&#9654;";
    if (on) { view.position = view.frame >= view.meta.frames - 1 ? 0 : view.frame; requestAnimationFrame(tick); }
  }

  // measure playback: `count` new frames, one per animation frame, once loaded; the tests and
  // the benchmark call it (docs/viewer.md quotes the figure)
  view.measure = async function (count) {
    const m = view.meta, n = Math.min(count, m.frames);
    for (let f = 0; f < n; f += blockFrames()) load(f);
    await Promise.all([...view.pending.values()]);
    const stamps = [], costs = [];
    await new Promise((done) => {
      let f = 0;
      function step(now) { setFrame(f); stamps.push(performance.now()); costs.push(view.drawTime); f++; if (f < n) requestAnimationFrame(step); else done(); }
      requestAnimationFrame(step);
    });
    const span = (stamps[stamps.length - 1] - stamps[0]) / 1000;
    const drawing = costs.reduce((a, b) => a + b, 0) / costs.length;
    return { frames: n, seconds: span, fps: (n - 1) / span, draw_ms: drawing, renderer: view.renderer.kind,
             springs: m.springs.count, canvas: [$("structure").width, $("structure").height] };
  };

  // --- hover and click -------------------------------------------------------------------
  function pick(px, py) {  // the element under the mouse: a point, a rotational spring, a spring
    const m = view.meta, xy = view.xy, t = view.transform;
    if (!xy || !t) return null;
    const X = (i) => t.ox + t.scale * xy[2 * i], Y = (i) => t.oy - t.scale * xy[2 * i + 1];
    let best = null, near = 7 * (window.devicePixelRatio || 1);
    for (let i = 0; i < m.points.count; i++) {
      const d = Math.hypot(X(i) - px, Y(i) - py);
      if (d < near) { near = d; best = { kind: "point", index: i }; }
    }
    if (best) return best;
    if (view.color === "moment" || view.color === "damage") {
      for (let r = 0; r < m.rotational.count; r++) {
        const j = m.rotational.points[3 * r + 1], d = Math.hypot(X(j) - px, Y(j) - py);
        if (d < near + 3) { near = d; best = { kind: "rotational", index: r }; }
      }
      if (best) return best;
    }
    near = 5 * (window.devicePixelRatio || 1);
    const sp = m.springs.points;
    for (let s = 0; s < m.springs.count; s++) {
      const ax = X(sp[2 * s]), ay = Y(sp[2 * s]), bx = X(sp[2 * s + 1]), by = Y(sp[2 * s + 1]);
      const dx = bx - ax, dy = by - ay, l2 = dx * dx + dy * dy;
      const u = l2 > 0 ? Math.max(0, Math.min(1, ((px - ax) * dx + (py - ay) * dy) / l2)) : 0;
      const d = Math.hypot(ax + u * dx - px, ay + u * dy - py);
      if (d < near) { near = d; best = { kind: "spring", index: s }; }
    }
    if (!best && m.rotational.count) {
      for (let r = 0; r < m.rotational.count; r++) {
        const j = m.rotational.points[3 * r + 1], d = Math.hypot(X(j) - px, Y(j) - py);
        if (d < near + 4) { near = d; best = { kind: "rotational", index: r }; }
      }
    }
    return best;
  }

  function describeElement(e) {
    const m = view.meta, v = view.values || {}, lines = [];
    const ids = e.kind === "point" ? m.points.ids : e.kind === "spring" ? m.springs.ids : m.rotational.ids;
    lines.push(`${e.kind === "rotational" ? "rotational spring" : e.kind} ${ids[e.index]}`);
    const dim = { point: "point", spring: "spring", rotational: "rotational_spring" }[e.kind];
    for (const [name, values] of Object.entries(v)) {
      if (m.variables[name] !== dim) continue;
      const units = m.units[name];
      lines.push(`${name.replace(/_/g, " ")} = ${values[e.index].toPrecision(5)}${units ? " " + units : ""}`);
    }
    if (e.kind === "point" && view.xy) {
      const dx = v.x[e.index] - m.points.x0[e.index], dy = v.y[e.index] - m.points.y0[e.index];
      lines.push(`displacement = ${Math.hypot(dx, dy).toPrecision(5)} m`);
    }
    return lines.join("\n");
  }

  function tip(e) {
    const box = $("tip");
    if (!e) { box.hidden = true; return; }
    box.textContent = describeElement(e);
    box.hidden = false;
    const ratio = window.devicePixelRatio || 1;
    box.style.left = `${view.mouse[0] / ratio + 14}px`; box.style.top = `${view.mouse[1] / ratio + 10}px`;
  }

  function mousePosition(event) {
    const r = $("overlay").getBoundingClientRect(), ratio = window.devicePixelRatio || 1;
    return [(event.clientX - r.left) * ratio, (event.clientY - r.top) * ratio];
  }

  // --- charts ----------------------------------------------------------------------------
  const charts = {};
  const number = (v) => (v === 0 ? "0" : Math.abs(v) < 1e-3 || Math.abs(v) >= 1e5 ? v.toExponential(1) : String(+v.toPrecision(4)));
  const ticks = (u, values) => values.map(number);
  function chart(id, title, time, series, options) {
    if (charts[id]) { charts[id].destroy(); delete charts[id]; }
    const box = $(id), width = box.clientWidth || 400;
    const palette = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2"];
    const opts = {
      title, width, height: 170, scales: { x: { time: false } }, legend: { live: true },
      axes: [{ label: options && options.xlabel || "t (s)", values: ticks },
             { label: options && options.ylabel || "", size: 64, values: ticks }],
      series: [{}, ...series.map((s, k) => ({ label: s.label, stroke: palette[k % palette.length], width: 1.3,
                                              points: { show: !!(options && options.points) } }))],
    };
    charts[id] = new uPlot(opts, [time, ...series.map((s) => s.values.map((v) => v ?? null))], box);
    return charts[id];
  }

  async function showHistory(e) {
    view.chosen = e; draw();
    const h = await api.history(e.kind, e.index);
    const what = e.kind === "rotational" ? "rotational spring" : e.kind;
    $("history-title").textContent = `${what} ${h.id}`;
    document.querySelector("#history .hint").hidden = true;
    const series = Object.entries(h.series).map(([q, s]) => ({ label: s.label, values: s.values }));
    // each quantity its own chart would be tall: one chart, the quantities as series
    view.historyChart = chart("history-chart", "", h.time, series);
    view.historyShown = { kind: e.kind, index: e.index, frames: h.time.length };
  }

  async function showEnergy() {
    if (!view.meta.energy) { $("energy").hidden = true; return; }
    $("energy").hidden = false;
    const e = await api.energy();
    chart("energy-chart", "energies", e.time, Object.entries(e.curves).map(([label, values]) => ({ label, values })),
          { ylabel: "J" });
    chart("residual-chart", "balance residual (stored + dissipated − supplied − initial)", e.time,
          [{ label: "residual", values: e.residual }], { ylabel: "J" });
  }

  // --- sweeps ----------------------------------------------------------------------------
  async function showSweep() {
    const s = await api.sweep();
    if (!s) return;
    view.sweep = s; $("sweep").hidden = false;
    const pickers = $("case-pickers"); pickers.textContent = "";
    const k = s.cases.indexOf(view.case ?? s.current);
    for (const [name, c] of Object.entries(s.swept)) {
      const label = document.createElement("label"), select = document.createElement("select");
      label.textContent = `${name} `; select.dataset.coordinate = name;
      const values = [...new Set(c.values.map(String))].sort((a, b) => (Number(a) - Number(b)) || a.localeCompare(b));
      for (const v of values) { const o = document.createElement("option"); o.value = o.textContent = v; select.append(o); }
      select.value = String(c.values[k]);
      select.onchange = chooseCase;
      label.append(select); pickers.append(label, " ");
    }
    for (const [id, names] of [["metric", Object.keys(s.numbers)], ["against", Object.keys(s.swept)]]) {
      const select = $(id); select.textContent = "";
      for (const n of names) { const o = document.createElement("option"); o.value = o.textContent = n; select.append(o); }
      select.onchange = overlayMetric;
    }
    overlayMetric();
  }

  async function chooseCase() {
    const s = view.sweep, wanted = {};
    for (const select of document.querySelectorAll("#case-pickers select")) wanted[select.dataset.coordinate] = select.value;
    const k = s.cases.findIndex((_, k) => Object.entries(wanted).every(([c, v]) => String(s.swept[c].values[k]) === v));
    if (k < 0) { message("no case has these swept values"); return; }
    message("");
    view.case = api.case = s.cases[k];
    await start();
  }

  function overlayMetric() {  // the metric against one swept value, the other swept values as the current case's
    const s = view.sweep, metric = $("metric").value, against = $("against").value;
    if (!metric || !against) return;
    const k = s.cases.indexOf(view.case ?? s.current), others = Object.keys(s.swept).filter((c) => c !== against);
    const rows = s.cases.map((_, j) => j).filter((j) => others.every((c) => String(s.swept[c].values[j]) === String(s.swept[c].values[k])));
    rows.sort((a, b) => s.swept[against].values[a] - s.swept[against].values[b]);
    const x = rows.map((j) => Number(s.swept[against].values[j])), y = rows.map((j) => s.numbers[metric].values[j]);
    const here = rows.map((j) => (j === k ? s.numbers[metric].values[j] : null));
    const units = s.numbers[metric].units;
    chart("metric-chart", "", x, [{ label: metric, values: y }, { label: "this case", values: here }],
          { xlabel: against, ylabel: units, points: true });
  }

  // --- live ------------------------------------------------------------------------------
  async function onLive(state) {
    const m = view.meta;
    if (!m) return;
    showStatus(state.status, state.path);
    if (state.generation !== m.generation) { await start(); return; }   // frames changed under us: start again
    if (state.frames === m.frames) return;
    const light = await api.meta(true);
    const grew = light.frames > m.frames;
    Object.assign(m, light);
    $("slider").max = Math.max(0, m.frames - 1);
    drawMarks();
    if (grew && $("follow").checked && !view.playing) setFrame(m.frames - 1);
    else if (m.frames && view.frame >= m.frames) setFrame(m.frames - 1);
    const now = performance.now();
    if (!view.lastLive || now - view.lastLive > 2000) {  // the charts: at most every 2 s
      view.lastLive = now;
      rescale(); showEnergy();
      if (view.historyShown) showHistory(view.chosen);
    }
  }

  function showStatus(status, path) {
    const box = $("status");
    box.textContent = `${path || ""} · ${status}`;
    box.className = status === "running" ? "running" : status === "complete" ? "" : "failed";
    view.live = status === "running";
    if (view.meta && !EMBEDDED) $("follow-box").hidden = !view.live && !view.following;
    if (view.live) view.following = true;
  }

  function message(text) { const box = $("message"); box.textContent = text; box.hidden = !text; }

  // --- start -----------------------------------------------------------------------------
  let starts = 0;
  async function start() {  // (again on a new case or generation: only the latest start goes on)
    const mine = ++starts;
    forget();
    view.ready = false;
    message("loading ...");
    const m = await api.meta();
    if (mine !== starts) return;
    view.meta = m;
    message(m.frames ? "" : "waiting for the first frames ...");
    document.title = `${m.title} · fydik viewer`;
    $("title").textContent = m.title;
    showStatus(m.status, m.path);
    const select = $("color"), keep = select.value;
    select.textContent = "";
    for (const name of [...Object.keys(m.colors), "none"]) {
      const o = document.createElement("option"); o.value = o.textContent = name; select.append(o);
    }
    view.color = keep && (keep in m.colors || keep === "none") ? keep : m.default_color;
    select.value = view.color;
    $("slider").max = Math.max(0, m.frames - 1);
    const latest = Math.max(0, m.frames - 1);  // a running simulation is shown at its newest frame
    view.frame = view.live && $("follow").checked ? latest : Math.min(view.frame, latest);
    $("slider").value = view.frame;
    view.bounds = null; view.xy = null;
    if (!view.renderer) view.renderer = chooseRenderer(m);
    resize();
    await rescale();
    if (mine !== starts) return;
    showEnergy();
    if (!view.sweep) showSweep();
    else overlayMetric();
    if (view.chosen) showHistory(view.chosen);
    view.ready = true;
  }

  $("slider").addEventListener("input", () => { play(false); setFrame(Number($("slider").value)); });
  $("play").addEventListener("click", () => play(!view.playing));
  $("speed").addEventListener("change", () => { view.fps = Number($("speed").value); });
  $("color").addEventListener("change", () => { view.color = $("color").value; forget(); rescale(); });
  $("broken").addEventListener("change", () => { view.broken = $("broken").value; draw(); });
  $("magnify").addEventListener("change", () => {
    const s = Number($("magnify").value);
    if (Number.isFinite(s) && s >= 0) { view.magnify = s; view.bounds = null; draw(); }
  });
  $("overlay").addEventListener("mousemove", (event) => {
    view.mouse = mousePosition(event);
    const e = pick(...view.mouse);
    const same = e && view.hover && e.kind === view.hover.kind && e.index === view.hover.index;
    view.hover = e;
    if (!same) draw();
    tip(e);
  });
  $("overlay").addEventListener("mouseleave", () => { view.hover = null; tip(null); draw(); });
  $("overlay").addEventListener("click", (event) => { const e = pick(...mousePosition(event)); if (e) showHistory(e); });
  document.addEventListener("keydown", (event) => {
    if (event.target.tagName === "INPUT" && event.target.type !== "range") return;
    if (event.key === " ") { event.preventDefault(); play(!view.playing); }
    if (event.key === "ArrowRight") setFrame(view.frame + 1);
    if (event.key === "ArrowLeft") setFrame(view.frame - 1);
  });
  window.addEventListener("resize", resize);
  view.fps = Number($("speed").value);
  start().then(() => api.live(onLive)).catch((error) => message(String(error)));
})();
