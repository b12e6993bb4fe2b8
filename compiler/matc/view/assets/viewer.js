/*
 * matc viewer: draws one compiled .mat file (the document that
 * matc/view/payload.py builds) with WebGL2, with the controls of the origin
 * node editor's viewer. Plain JavaScript, no modules, no dependencies, no eval:
 * the same file runs served by `matc view`, inline in the page that
 * `matc view --export` writes, and in the VS Code webview under a strict CSP.
 *
 * Boot: <script id="matc-boot" type="application/json"> holds
 *   {"transport": "server"|"embedded"|"vscode", "material": NAME|null,
 *    "canvas": [w, h]|null, "antialias": bool, "mesh": NAME,
 *    "mesh_file": BASENAME|null (`matc view --mesh FILE`: the mesh "file", its arrays
 *    served as mesh/file.bin or embedded; the button is labelled BASENAME),
 *    "document": {...}, "meshes": {name: base64}}   (the last two: embedded)
 * Query parameters override it: ?size=WxH (drawing buffer exactly W x H pixels,
 * devicePixelRatio ignored), ?aa=0, ?material=NAME, ?mesh=NAME, ?scene=NAME (a
 * written scene to pick once the first document lists it; boot "scene" too).
 *
 * Test hooks, stable (the Python tests and bench/viewer.py use them):
 *   window.matcViewer = {
 *     documents   documents received (good or not)
 *     programs    the generation: programs switched to. One per good document,
 *                 material change or preview-node change, counted when the
 *                 program (or the fallback, when WebGL rejects it) is in place
 *     frames      frames drawn
 *     ready       true once a frame with a real program (not the fallback) is drawn
 *     log         the last 200 of {kind: "document"|"frame"|"error", at: Date.now(),
 *                 generation}
 *     state()     {mesh, drawnMesh (a scene's own file: "scene:NAME:FILE"), material, node,
 *                  camera: {yaw, pitch, distance, fov},
 *                  light: {color, diffuse, ambient, direction}, (both null until the
 *                  first document brings the scene), params: {name: [values]},
 *                  overlay (diagnostics or a driver log shown), fallback, lastError,
 *                  pending (a mesh, program, texture or scene's document still loading),
 *                  scene: {name (the written scene drawn, null: the default), wanted,
 *                          values: {light: {field: [values]}},
 *                          settings: {exposure, environment_intensity, environment_rotation},
 *                          environment (its cube map bound), background (drawn),
 *                          gizmos: [{light, dynamic, visible, x, y}] (px in the stage)}}
 *     capture()   {width, height, rgba}: the drawing buffer after a synchronous
 *                 redraw, base64 RGBA rows top to bottom
 *     measureFps(ms)  Promise of {frames, seconds, fps}: redraws through the real
 *                 draw path on every animation frame for ms milliseconds
 *     setMesh(name), setCamera({yaw, pitch, distance, fov}),
 *     setLight({color, diffuse, ambient, direction | yaw, pitch}),
 *     setParam(name, values), setMaterial(name), setNode(name | null),
 *     setScene(name | null), setSceneLight(light, field, values) (light null: the
 *                 scene's exposure, environment_intensity, environment_rotation),
 *     setBackground(bool) (a scene's environment behind the mesh),
 *                 the UI's own code paths; each returns idle()
 *     idle()      Promise resolved by the next frame drawn with nothing pending
 *   }
 */
(function () {
  "use strict";

  // The camera, light and background defaults come with the first document
  // (its "scene": matc.scene.PREVIEW), so the page and matc preview share them.
  var MESHES = ["sphere", "cube", "cylinder", "teapot", "plane"];
  // The user's own mesh (`matc view --mesh FILE`): read by the compiler and
  // served as its arrays under this name, labelled with the file's base name
  // (boot "mesh_file"); never fetched by its path.
  var FILE_MESH = "file";
  // A written scene's own mesh file (`mesh = "model.glb"`: its document's scene
  // entry names it, "mesh_file"): drawn while that scene is shown, unless
  // --mesh FILE replaces every scene's; served as mesh/file.bin?scene=NAME
  // (embedded: boot.meshes["scene:NAME"]), never fetched by its path. The page
  // names it SCENE_MESH + NAME + ":" + the file's base name, so a save that
  // names another file is fetched and uploaded anew (meshes are kept by name).
  var SCENE_MESH = "scene:";

  function meshScene(name) {
    return name.slice(SCENE_MESH.length).split(":")[0]; // a scene's name has no ":"
  }

  function meshNames(boot) {
    return boot.mesh_file ? MESHES.concat([FILE_MESH]) : MESHES;
  }
  var ATTRIBUTES = [
    ["VertexPosition", 3, "positions"],
    ["VertexTexCoord", 2, "texcoords"],
    ["VertexNormal", 3, "normals"],
    ["VertexTangent", 4, "tangents"],
  ];
  var LOG_KEEP = 200;

  // ---- small helpers ----

  function clamp(v, lo, hi) {
    return Math.min(hi, Math.max(lo, v));
  }

  function h(tag, props, children) {
    var node = document.createElement(tag);
    var key;
    for (key in props || {}) {
      var value = props[key];
      if (value === null || value === undefined || value === false) continue;
      if (key === "class") node.className = value;
      else if (key === "text") node.textContent = value;
      else if (key.slice(0, 2) === "on") node.addEventListener(key.slice(2), value);
      else node.setAttribute(key, value === true ? "" : String(value));
    }
    (children || []).forEach(function (child) {
      if (child !== null && child !== undefined && child !== false) {
        node.appendChild(typeof child === "string" ? document.createTextNode(child) : child);
      }
    });
    return node;
  }

  function svgIcon(path) {
    var ns = "http://www.w3.org/2000/svg";
    var svg = document.createElementNS(ns, "svg");
    svg.setAttribute("viewBox", "0 0 16 16");
    svg.setAttribute("aria-hidden", "true");
    var p = document.createElementNS(ns, "path");
    p.setAttribute("d", path);
    svg.appendChild(p);
    return svg;
  }

  function decodeBase64(text) {
    var binary = atob(text);
    var bytes = new Uint8Array(binary.length);
    for (var i = 0; i < binary.length; i++) bytes[i] = binary.charCodeAt(i);
    return bytes.buffer;
  }

  function encodeBase64(bytes) {
    var parts = [];
    for (var i = 0; i < bytes.length; i += 0x8000) {
      parts.push(String.fromCharCode.apply(null, bytes.subarray(i, i + 0x8000)));
    }
    return btoa(parts.join(""));
  }

  function toHex(rgb) {
    return (
      "#" +
      rgb
        .slice(0, 3)
        .map(function (v) {
          var byte = Math.round(clamp(v, 0, 1) * 255);
          return (byte < 16 ? "0" : "") + byte.toString(16);
        })
        .join("")
    );
  }

  function fromHex(hex) {
    return [1, 3, 5].map(function (i) {
      return parseInt(hex.slice(i, i + 2), 16) / 255;
    });
  }

  function format(v) {
    if (!isFinite(v)) return String(v);
    var a = Math.abs(v);
    var text = a >= 100 ? v.toFixed(1) : a >= 10 ? v.toFixed(2) : v.toFixed(3);
    return text.replace(/\.?0+$/, "") || "0";
  }

  function plural(n, word) {
    return n + " " + word + (n === 1 ? "" : "s");
  }

  // ---- matrices: row-major maths (m[row * 4 + col]), uploaded column-major ----

  function identity() {
    return [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1];
  }

  function multiply(a, b) {
    var out = new Array(16);
    for (var r = 0; r < 4; r++) {
      for (var c = 0; c < 4; c++) {
        var sum = 0;
        for (var k = 0; k < 4; k++) sum += a[r * 4 + k] * b[k * 4 + c];
        out[r * 4 + c] = sum;
      }
    }
    return out;
  }

  function rotation(axis, degrees) {
    // render.py's _rotation: axis 0 is X, 1 is Y, 2 is Z
    var radians = (degrees * Math.PI) / 180;
    var c = Math.cos(radians);
    var s = Math.sin(radians);
    var ij = [[1, 2], [2, 0], [0, 1]][axis];
    var i = ij[0];
    var j = ij[1];
    var m = identity();
    m[i * 4 + i] = c;
    m[i * 4 + j] = -s;
    m[j * 4 + i] = s;
    m[j * 4 + j] = c;
    return m;
  }

  function perspective(fov, aspect, near, far) {
    var f = 1 / Math.tan((fov * Math.PI) / 360);
    return [
      f / aspect, 0, 0, 0,
      0, f, 0, 0,
      0, 0, (far + near) / (near - far), (2 * far * near) / (near - far),
      0, 0, -1, 0,
    ];
  }

  function modelView(camera) {
    var push = identity();
    push[11] = -camera.distance;
    return multiply(push, multiply(rotation(0, camera.pitch), rotation(1, camera.yaw)));
  }

  function columnMajor(m, n) {
    var out = new Float32Array(n * n);
    for (var r = 0; r < n; r++) for (var c = 0; c < n; c++) out[c * n + r] = m[r * 4 + c];
    return out;
  }

  function normalMatrix(mv) {
    // inverse-transpose of the upper 3x3 = cofactor matrix / determinant
    function a(r, c) {
      return mv[r * 4 + c];
    }
    var cof = [];
    for (var r = 0; r < 3; r++) {
      for (var c = 0; c < 3; c++) {
        var r1 = (r + 1) % 3, r2 = (r + 2) % 3, c1 = (c + 1) % 3, c2 = (c + 2) % 3;
        cof.push(a(r1, c1) * a(r2, c2) - a(r1, c2) * a(r2, c1));
      }
    }
    var det = a(0, 0) * cof[0] + a(0, 1) * cof[1] + a(0, 2) * cof[2];
    var out = new Float32Array(9);
    for (var row = 0; row < 3; row++) {
      for (var col = 0; col < 3; col++) out[col * 3 + row] = cof[row * 3 + col] / det;
    }
    return out;
  }

  // ---- a scene's environment (view/environment.py) ----

  // EnvironmentMatrix, column-major: eye space to environment space, the view's
  // rotation undone, then the environment's `degrees` about +Y
  // (matc.environment.rotation_matrix(degrees) x the model-view's 3x3 transposed,
  // as matc.preview.environment.matrix).
  function environmentMatrix(camera, degrees) {
    var mv = modelView(camera);
    var radians = (degrees * Math.PI) / 180;
    var c = Math.cos(radians);
    var s = Math.sin(radians);
    var turn = [c, 0, -s, 0, 1, 0, s, 0, c];
    var out = new Float32Array(9);
    for (var r = 0; r < 3; r++) {
      for (var col = 0; col < 3; col++) {
        var sum = 0; // (turn x mv^T)[r][col] = sum_k turn[r][k] mv[col][k]
        for (var k = 0; k < 3; k++) sum += turn[r * 3 + k] * mv[col * 4 + k];
        out[col * 3 + r] = sum;
      }
    }
    return out;
  }

  // A 4x4 row-major inverse (Gauss-Jordan with partial pivoting): the
  // background's InverseProjection.
  function inverse(m) {
    var a = [];
    for (var r = 0; r < 4; r++) a.push(m.slice(r * 4, r * 4 + 4).concat([0, 0, 0, 0].map(function (_, c) { return c === r ? 1 : 0; })));
    for (var col = 0; col < 4; col++) {
      var pivot = col;
      for (var row = col + 1; row < 4; row++) if (Math.abs(a[row][col]) > Math.abs(a[pivot][col])) pivot = row;
      var swap = a[col]; a[col] = a[pivot]; a[pivot] = swap;
      var d = a[col][col];
      for (var j = 0; j < 8; j++) a[col][j] /= d;
      for (var other = 0; other < 4; other++) {
        if (other === col) continue;
        var f = a[other][col];
        for (var i = 0; i < 8; i++) a[other][i] -= f * a[col][i];
      }
    }
    var out = [];
    for (var q = 0; q < 4; q++) out = out.concat(a[q].slice(4));
    return out;
  }

  // An orthographic scene's camera sees what the perspective one sees at the
  // mesh's centre (its half-height: distance * tan(fov / 2)).
  function orthographic(camera, aspect, near, far) {
    var top = camera.distance * Math.tan((camera.fov * Math.PI) / 360);
    return [
      1 / (top * aspect), 0, 0, 0,
      0, 1 / top, 0, 0,
      0, 0, 2 / (near - far), (far + near) / (near - far),
      0, 0, 0, 1,
    ];
  }

  function projection(camera, aspect, ortho) {
    return ortho ? orthographic(camera, aspect, 0.1, 100) : perspective(camera.fov, aspect, 0.1, 100);
  }

  function sceneUniforms(camera, light, aspect, ortho) {
    var mv = modelView(camera);
    var mvp = multiply(projection(camera, aspect, ortho), mv);
    return {
      MVP: ["mat4", columnMajor(mvp, 4)],
      ModelViewMatrix: ["mat4", columnMajor(mv, 4)],
      NormalMatrix: ["mat3", normalMatrix(mv)],
      LightDirStatic: ["vec3", light.direction],
      LightColor: ["vec3", light.color],
      LightDiffuseIntensity: ["float", [light.diffuse]],
      LightAmbientIntensity: ["float", [light.ambient]],
    };
  }

  // ---- meshes: payload.mesh_buffer's little-endian layout ----

  function decodeMesh(buffer) {
    var head = new Uint32Array(buffer, 0, 2);
    var n = head[0];
    var m = head[1];
    var offset = 8;
    function floats(count) {
      var array = new Float32Array(buffer, offset, count);
      offset += count * 4;
      return array;
    }
    var mesh = {
      vertices: n,
      triangles: m,
      positions: floats(n * 3),
      normals: floats(n * 3),
      texcoords: floats(n * 2),
      tangents: floats(n * 4),
    };
    mesh.indices = new Uint32Array(buffer, offset, m * 3);
    if (offset + m * 12 !== buffer.byteLength) throw new Error("mesh buffer has the wrong length");
    return mesh;
  }

  // ---- the fallback: render.py's magenta checker, in GLSL ES 3.00 ----

  var FALLBACK_VERTEX = [
    "#version 300 es",
    "precision highp float;",
    "in vec3 VertexPosition;",
    "in vec2 VertexTexCoord;",
    "in vec3 VertexNormal;",
    "uniform mat4 MVP;",
    "uniform mat3 NormalMatrix;",
    "out vec2 TexCoord;",
    "out vec3 Normal;",
    "void main() {",
    "    TexCoord = VertexTexCoord;",
    "    Normal = NormalMatrix * VertexNormal;",
    "    gl_Position = MVP * vec4(VertexPosition, 1.0);",
    "}",
    "",
  ].join("\n");
  var FALLBACK_FRAGMENT = [
    "#version 300 es",
    "precision highp float;",
    "in vec2 TexCoord;",
    "in vec3 Normal;",
    "layout(location = 0) out vec4 FragColor;",
    "void main() {",
    "    float check = mod(floor(TexCoord.x * 8.0) + floor(TexCoord.y * 8.0), 2.0);",
    "    float light = 0.35 + 0.65 * max(normalize(Normal).z, 0.0);",
    "    FragColor = vec4(mix(vec3(1.0, 0.0, 1.0), vec3(0.15, 0.0, 0.15), check) * light, 1.0);",
    "}",
    "",
  ].join("\n");

  // ---- the renderer: WebGL2 state, caches of programs, meshes and textures ----

  function createRenderer(canvas, antialias) {
    var gl = canvas.getContext("webgl2", {
      alpha: false,
      antialias: antialias,
      depth: true,
      preserveDrawingBuffer: true,
      premultipliedAlpha: false,
    });
    if (!gl) return null;
    var programs = new Map(); // vertex + NUL + fragment -> entry
    var meshes = new Map(); // name -> uploaded mesh
    var textures = new Map(); // url -> {texture, ready (Promise), error}
    var cubes = new Map(); // an environment's url -> {texture, ready (Promise), error}
    var empty = null; // the background's vertex array: no attributes
    var fallback = null;

    function compile(vertex, fragment) {
      var key = vertex + "\u0000" + fragment;
      var entry = programs.get(key);
      if (entry) return entry;
      entry = link(vertex, fragment);
      entry.key = key;
      programs.set(key, entry);
      return entry;
    }

    function link(vertex, fragment) {
      var program = gl.createProgram();
      var stages = [
        ["vertex", gl.VERTEX_SHADER, vertex],
        ["fragment", gl.FRAGMENT_SHADER, fragment],
      ].map(function (stage) {
        var shader = gl.createShader(stage[1]);
        gl.shaderSource(shader, stage[2]);
        gl.compileShader(shader);
        gl.attachShader(program, shader);
        return [stage[0], shader];
      });
      gl.linkProgram(program);
      var log = null;
      if (!gl.getProgramParameter(program, gl.LINK_STATUS)) {
        log = stages
          .map(function (stage) {
            var text = gl.getShaderParameter(stage[1], gl.COMPILE_STATUS) ? "" : gl.getShaderInfoLog(stage[1]);
            return text ? stage[0] + " shader:\n" + text.trim() : "";
          })
          .concat([gl.getProgramInfoLog(program) || ""])
          .filter(Boolean)
          .join("\n")
          .trim() || "the program did not link (the driver gave no log)";
      }
      stages.forEach(function (stage) {
        gl.detachShader(program, stage[1]);
        gl.deleteShader(stage[1]);
      });
      if (log) {
        gl.deleteProgram(program);
        return { program: null, error: log };
      }
      return { program: program, error: null, locations: new Map(), arrays: new Map() };
    }

    function fallbackProgram() {
      if (!fallback) fallback = link(FALLBACK_VERTEX, FALLBACK_FRAGMENT);
      return fallback;
    }

    function mesh(name, data) {
      var uploaded = meshes.get(name);
      if (uploaded || !data) return uploaded || null;
      uploaded = { name: name, buffers: {}, triangles: data.triangles, vertices: data.vertices };
      ATTRIBUTES.forEach(function (attribute) {
        var buffer = gl.createBuffer();
        gl.bindBuffer(gl.ARRAY_BUFFER, buffer);
        gl.bufferData(gl.ARRAY_BUFFER, data[attribute[2]], gl.STATIC_DRAW);
        uploaded.buffers[attribute[0]] = buffer;
      });
      uploaded.indices = gl.createBuffer();
      gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, uploaded.indices);
      gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, data.indices, gl.STATIC_DRAW);
      gl.bindBuffer(gl.ARRAY_BUFFER, null);
      meshes.set(name, uploaded);
      return uploaded;
    }

    function vertexArray(entry, uploaded) {
      var vao = entry.arrays.get(uploaded.name);
      if (vao) return vao;
      vao = gl.createVertexArray();
      gl.bindVertexArray(vao);
      ATTRIBUTES.forEach(function (attribute) {
        var location = gl.getAttribLocation(entry.program, attribute[0]);
        if (location < 0) return;
        gl.bindBuffer(gl.ARRAY_BUFFER, uploaded.buffers[attribute[0]]);
        gl.enableVertexAttribArray(location);
        gl.vertexAttribPointer(location, attribute[1], gl.FLOAT, false, 0, 0);
      });
      gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, uploaded.indices);
      gl.bindVertexArray(null);
      gl.bindBuffer(gl.ARRAY_BUFFER, null);
      entry.arrays.set(uploaded.name, vao);
      return vao;
    }

    // A texture as its sampler binds it (the manifest's colour space, wrap,
    // filter and a missing file's default, as matc.preview.textures does): one
    // per URL and state.
    function texture(sampler) {
      var state = {
        srgb: sampler.color_space === "srgb",
        wrap: sampler.wrap || "repeat",
        filter: sampler.filter || "trilinear",
        default: sampler.default || null,
      };
      var key = sampler.url + "\u0000" + JSON.stringify(state);
      var cached = textures.get(key);
      if (cached) return cached;
      cached = { texture: gl.createTexture(), error: null, url: sampler.url };
      // a missing file's default: nothing to fetch (the document names it only then)
      var image = state.default ? Promise.reject(null) : loadImage(sampler.url);
      cached.ready = image.then(
        function (image) {
          upload(cached.texture, image, state);
        },
        function () {
          if (!state.default) cached.error = "could not load the texture " + sampler.url;
          upload(cached.texture, null, state);
        }
      );
      textures.set(key, cached);
      return cached;
    }

    function loadImage(url) {
      return new Promise(function (resolve, reject) {
        var image = new Image();
        // A VS Code webview's textures come from another origin (asWebviewUri's, sent
        // with Access-Control-Allow-Origin: *): WebGL takes them only from a CORS request.
        if (/^https?:/i.test(url) && new URL(url).origin !== window.location.origin) image.crossOrigin = "anonymous";
        image.onload = function () {
          resolve(image);
        };
        image.onerror = reject;
        image.src = url;
      });
    }

    function upload(handle, image, state) {
      var format = state.srgb ? gl.SRGB8_ALPHA8 : gl.RGBA8; // sRGB: decoded before filtering
      gl.bindTexture(gl.TEXTURE_2D, handle);
      gl.pixelStorei(gl.UNPACK_FLIP_Y_WEBGL, true);
      gl.pixelStorei(gl.UNPACK_PREMULTIPLY_ALPHA_WEBGL, false);
      gl.pixelStorei(gl.UNPACK_COLORSPACE_CONVERSION_WEBGL, gl.NONE);
      if (image) {
        gl.texImage2D(gl.TEXTURE_2D, 0, format, gl.RGBA, gl.UNSIGNED_BYTE, image);
      } else {
        // a missing file: its default (8 bits, rounded, as the preview's), else grey
        var texel = state.default ? state.default.map(function (v) { return Math.round(Math.min(Math.max(v, 0), 1) * 255); }) : [128, 128, 128, 255];
        gl.texImage2D(gl.TEXTURE_2D, 0, format, 1, 1, 0, gl.RGBA, gl.UNSIGNED_BYTE, new Uint8Array(texel));
      }
      var trilinear = state.filter === "trilinear";
      if (trilinear) gl.generateMipmap(gl.TEXTURE_2D);
      var filters = { trilinear: [gl.LINEAR_MIPMAP_LINEAR, gl.LINEAR], linear: [gl.LINEAR, gl.LINEAR], nearest: [gl.NEAREST, gl.NEAREST] };
      var filter = filters[state.filter] || filters.trilinear;
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, filter[0]);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, filter[1]);
      var wraps = { repeat: gl.REPEAT, clamp: gl.CLAMP_TO_EDGE, mirror: gl.MIRRORED_REPEAT };
      var wrap = wraps[state.wrap] || gl.REPEAT;
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, wrap);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, wrap);
      gl.bindTexture(gl.TEXTURE_2D, null);
    }

    // A scene's environment: the data file's mips (RGBA16F, mip-major, faces
    // +X..-Z, rows from t = 0) into a cube texture, trilinear, clamped.
    function cube(url, spec, load) {
      var cached = cubes.get(url);
      if (cached) return cached;
      cached = { texture: gl.createTexture(), error: null };
      cached.ready = load(url).then(
        function (buffer) {
          if (buffer.byteLength !== spec.bytes) throw new Error("it has " + buffer.byteLength + " bytes, not " + spec.bytes);
          uploadCube(cached.texture, spec, buffer);
        }
      ).catch(function (error) {
        cached.error = "could not load the environment " + url + ": " + (error && error.message ? error.message : error);
      });
      cubes.set(url, cached);
      return cached;
    }

    function uploadCube(handle, spec, buffer) {
      gl.bindTexture(gl.TEXTURE_CUBE_MAP, handle);
      gl.pixelStorei(gl.UNPACK_FLIP_Y_WEBGL, false);
      gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
      spec.mips.forEach(function (mip, level) {
        for (var face = 0; face < 6; face++) {
          var texels = new Uint16Array(buffer, mip.offset + face * mip.face_bytes, mip.face_bytes / 2);
          gl.texImage2D(gl.TEXTURE_CUBE_MAP_POSITIVE_X + face, level, gl.RGBA16F, mip.size, mip.size, 0, gl.RGBA, gl.HALF_FLOAT, texels);
        }
      });
      gl.texParameteri(gl.TEXTURE_CUBE_MAP, gl.TEXTURE_BASE_LEVEL, 0);
      gl.texParameteri(gl.TEXTURE_CUBE_MAP, gl.TEXTURE_MAX_LEVEL, spec.mips.length - 1);
      gl.texParameteri(gl.TEXTURE_CUBE_MAP, gl.TEXTURE_MIN_FILTER, gl.LINEAR_MIPMAP_LINEAR);
      gl.texParameteri(gl.TEXTURE_CUBE_MAP, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
      [gl.TEXTURE_WRAP_S, gl.TEXTURE_WRAP_T, gl.TEXTURE_WRAP_R].forEach(function (wrap) {
        gl.texParameteri(gl.TEXTURE_CUBE_MAP, wrap, gl.CLAMP_TO_EDGE);
      });
      gl.bindTexture(gl.TEXTURE_CUBE_MAP, null);
    }

    function setUniforms(entry, uniforms) {
      Object.keys(uniforms).forEach(function (name) {
        var where = location(entry, name);
        if (where !== null) setUniform(where, uniforms[name][0], uniforms[name][1]);
      });
    }

    function bindCube(entry, environment) {
      gl.activeTexture(gl.TEXTURE0 + environment.unit);
      gl.bindTexture(gl.TEXTURE_CUBE_MAP, environment.texture);
      var where = location(entry, environment.name);
      if (where !== null) gl.uniform1i(where, environment.unit);
    }

    // The environment behind the mesh: one triangle over the viewport, no depth written.
    function drawBackground(environment) {
      var background = environment.background;
      gl.useProgram(background.entry.program);
      setUniforms(background.entry, background.uniforms);
      bindCube(background.entry, { texture: environment.texture, unit: environment.unit, name: "EnvironmentSpecular" });
      if (!empty) empty = gl.createVertexArray();
      gl.bindVertexArray(empty);
      gl.disable(gl.DEPTH_TEST);
      gl.depthMask(false);
      gl.drawArrays(gl.TRIANGLES, 0, 3);
      gl.depthMask(true);
      gl.enable(gl.DEPTH_TEST);
      gl.bindVertexArray(null);
    }

    function location(entry, name) {
      if (!entry.locations.has(name)) entry.locations.set(name, gl.getUniformLocation(entry.program, name));
      return entry.locations.get(name);
    }

    function setUniform(where, type, value) {
      switch (type) {
        case "float": gl.uniform1f(where, value[0]); break;
        case "vec2": gl.uniform2fv(where, value); break;
        case "vec3": gl.uniform3fv(where, value); break;
        case "vec4": gl.uniform4fv(where, value); break;
        case "mat3": gl.uniformMatrix3fv(where, false, value); break;
        case "mat4": gl.uniformMatrix4fv(where, false, value); break;
        case "int": gl.uniform1i(where, value[0]); break;
        default: throw new Error("uniform type " + type + " is not known to the viewer");
      }
    }

    // frame = {entry, uniforms: {name: [type, value]}, textures: [{name, unit, texture}],
    //          mesh (uploaded) | null, blend: bool,
    //          environment: {name, unit, texture, background: {entry, uniforms} | null} | null}
    function draw(frame) {
      gl.bindFramebuffer(gl.FRAMEBUFFER, null);
      gl.viewport(0, 0, gl.drawingBufferWidth, gl.drawingBufferHeight);
      gl.clearColor(frame.background[0], frame.background[1], frame.background[2], frame.background[3]);
      gl.clearDepth(1.0);
      gl.enable(gl.DEPTH_TEST);
      gl.depthFunc(gl.LESS);
      gl.depthMask(true);
      gl.disable(gl.CULL_FACE);
      gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
      if (!frame.entry || !frame.entry.program || !frame.mesh) return false;
      var entry = frame.entry;
      var environment = frame.environment;
      if (environment && environment.background && environment.background.entry.program) drawBackground(environment);
      gl.useProgram(entry.program);
      setUniforms(entry, frame.uniforms);
      frame.textures.forEach(function (bound) {
        gl.activeTexture(gl.TEXTURE0 + bound.unit);
        gl.bindTexture(gl.TEXTURE_2D, bound.texture);
        var where = location(entry, bound.name);
        if (where !== null) gl.uniform1i(where, bound.unit);
      });
      if (environment) bindCube(entry, environment);
      if (frame.blend) {
        gl.enable(gl.BLEND);
        gl.blendFunc(gl.SRC_ALPHA, gl.ONE_MINUS_SRC_ALPHA);
      } else {
        gl.disable(gl.BLEND);
      }
      gl.bindVertexArray(vertexArray(entry, frame.mesh));
      gl.drawElements(gl.TRIANGLES, frame.mesh.triangles * 3, gl.UNSIGNED_INT, 0);
      gl.bindVertexArray(null);
      gl.disable(gl.BLEND);
      return true;
    }

    function readPixels() {
      var width = gl.drawingBufferWidth;
      var height = gl.drawingBufferHeight;
      var pixels = new Uint8Array(width * height * 4);
      gl.readPixels(0, 0, width, height, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
      var rows = new Uint8Array(pixels.length);
      var stride = width * 4;
      for (var y = 0; y < height; y++) {
        rows.set(pixels.subarray((height - 1 - y) * stride, (height - y) * stride), y * stride);
      }
      return { width: width, height: height, rgba: encodeBase64(rows) };
    }

    // programs and textures that nothing refers to any more
    function prune(keepPrograms, keepUrls) {
      programs.forEach(function (entry, key) {
        if (keepPrograms.indexOf(entry) >= 0) return;
        if (entry.program) {
          entry.arrays.forEach(function (vao) {
            gl.deleteVertexArray(vao);
          });
          gl.deleteProgram(entry.program);
        }
        programs.delete(key);
      });
      [textures, cubes].forEach(function (cache) {
        cache.forEach(function (cached, key) {
          if (keepUrls.indexOf(cached.url || key) >= 0) return;
          cached.ready.then(function () {
            gl.deleteTexture(cached.texture);
          });
          cache.delete(key);
        });
      });
    }

    function reset() {
      programs.clear();
      meshes.clear();
      textures.clear();
      cubes.clear();
      empty = null;
      fallback = null;
    }

    return {
      gl: gl,
      compile: compile,
      fallbackProgram: fallbackProgram,
      mesh: mesh,
      cube: cube,
      texture: texture,
      draw: draw,
      readPixels: readPixels,
      prune: prune,
      reset: reset,
    };
  }

  // ---- transports: how documents and meshes reach the page ----
  // Each is {start(onDocument, onConnection), mesh(name) -> Promise<ArrayBuffer>,
  //          environment(url) -> Promise<ArrayBuffer> (a scene's cube map data),
  //          sceneMeshes (true: mesh(SCENE_MESH + S) gives scene S's own mesh file;
  //          VS Code's matc.viewMesh with the document's URI too),
  //          node(material, name) -> Promise<program | null>,
  //          glsl(material) -> Promise<{fragment, vertex} | null>,
  //          save(filename, text), reveal(line) | null, remember(state), recall()}.
  // Documents from a server or VS Code leave node programs out (a big material
  // would compile one per binding on every save); node() asks for the one shown.
  // A server's documents also leave out the GLSL 4.00 twin (a second code
  // generation on every save); glsl() asks for it when the shader panel shows it.

  function download(filename, text) {
    var url = URL.createObjectURL(new Blob([text], { type: "text/plain" }));
    var link = h("a", { href: url, download: filename });
    document.body.appendChild(link);
    link.click();
    link.remove();
    setTimeout(function () {
      URL.revokeObjectURL(url);
    }, 1000);
  }

  function serverTransport() {
    var source = null;
    var scene = null; // the written scene whose documents the stream carries (null: the default)
    function start(onDocument, onConnection) {
      var opened = (source = new EventSource("events" + (scene === null ? "" : "?scene=" + encodeURIComponent(scene))));
      source.addEventListener("document", function (event) {
        if (opened === source) onDocument(JSON.parse(event.data));
      });
      source.onopen = function () {
        onConnection(true);
      };
      source.onerror = function () {
        if (opened !== source) return;
        onConnection(false);
        if (source.readyState === EventSource.CLOSED) {
          // the server answered but not with events: EventSource gives up, we do not
          setTimeout(function () {
            if (opened === source) start(onDocument, onConnection);
          }, 1000);
        }
      };
      return { documents: onDocument, connection: onConnection };
    }
    var handlers = null;
    return {
      start: function (onDocument, onConnection) {
        handlers = start(onDocument, onConnection);
      },
      // A new stream of the scene's documents: the server rebuilds the file in it.
      scene: function (name) {
        scene = name;
        if (source) source.close();
        if (handlers) start(handlers.documents, handlers.connection);
      },
      sceneMeshes: true, // mesh(SCENE_MESH + S): a written scene's own mesh file
      mesh: function (name) {
        var url = name.indexOf(SCENE_MESH) === 0
          ? "mesh/" + FILE_MESH + ".bin?scene=" + encodeURIComponent(meshScene(name))
          : "mesh/" + encodeURIComponent(name) + ".bin";
        return fetch(url).then(function (response) {
          if (!response.ok) throw new Error("mesh " + name + ": HTTP " + response.status);
          return response.arrayBuffer();
        });
      },
      environment: function (url) {
        return fetch(url).then(function (response) {
          if (!response.ok) throw new Error("HTTP " + response.status);
          return response.arrayBuffer();
        });
      },
      node: function (material, name) {
        var query = "material=" + encodeURIComponent(material) + "&name=" + encodeURIComponent(name);
        return fetch("node?" + query).then(function (response) {
          if (response.status === 404) return null;
          if (!response.ok) throw new Error("node " + name + ": HTTP " + response.status);
          return response.json();
        });
      },
      glsl: function (material) {
        return fetch("glsl?material=" + encodeURIComponent(material)).then(function (response) {
          if (response.status === 404) return null;
          if (!response.ok) throw new Error("GLSL of " + material + ": HTTP " + response.status);
          return response.json();
        });
      },
      save: download,
      reveal: null,
      remember: function () {},
      recall: function () {
        return null;
      },
    };
  }

  function embeddedTransport(boot) {
    var onDocumentEmbedded = null;
    return {
      start: function (onDocument, onConnection) {
        onDocumentEmbedded = onDocument;
        onConnection(true);
        if (boot.document) {
          Promise.resolve(boot.document).then(onDocument);
        }
      },
      sceneMeshes: true, // boot.meshes carries each scene's own mesh file
      mesh: function (name) {
        var key = name.indexOf(SCENE_MESH) === 0 ? SCENE_MESH + meshScene(name) : name;
        var text = (boot.meshes || {})[key];
        if (!text) return Promise.reject(new Error("mesh " + name + " is not in this page"));
        return Promise.resolve(decodeBase64(text));
      },
      // environment/SCENE.bin: the page carries each scene's (boot.environments)
      environment: function (url) {
        var scene = url.replace(/^environment\//, "").replace(/\.bin$/, "");
        var text = (boot.environments || {})[scene];
        if (!text) return Promise.reject(new Error("it is not in this page"));
        return Promise.resolve(decodeBase64(text));
      },
      scene: function (name) {
        var doc = name === null ? boot.document : (boot.scene_documents || {})[name];
        if (doc && onDocumentEmbedded) Promise.resolve(doc).then(onDocumentEmbedded);
      },
      node: function (material, name) {
        // An exported page carries every node's program in its default document
        // (a node preview is unlit: a scene's document leaves them out).
        var found = ((boot.document && boot.document.materials) || []).filter(function (m) { return m.name === material; })[0];
        var node = found && found.nodes.filter(function (n) { return n.name === name; })[0];
        return Promise.resolve(node && node.program ? node.program : null);
      },
      glsl: function () {
        return Promise.resolve(null); // and every material's GLSL 4.00
      },
      save: download,
      reveal: null,
      remember: function () {},
      recall: function () {
        return null;
      },
    };
  }

  function vscodeTransport() {
    /* global acquireVsCodeApi */
    var api = acquireVsCodeApi();
    var waiting = new Map(); // mesh name -> [{resolve, reject}]
    var nodes = new Map(); // material + "\u0000" + node -> [{resolve, reject}]
    var environments = new Map(); // url -> [{resolve, reject}]
    return {
      start: function (onDocument, onConnection) {
        window.addEventListener("message", function (event) {
          var message = event.data || {};
          if (message.type === "document") onDocument(message.document);
          else if (message.type === "mesh") answerMesh(message);
          else if (message.type === "node") answerNode(message);
          else if (message.type === "environment") answerEnvironment(message);
        });
        onConnection(true);
        api.postMessage({ type: "ready" });
      },
      // The extension asks the language server for documents built in the
      // written scene (matc.viewDocument's {"scene": NAME}); null: the default.
      scene: function (name) {
        api.postMessage({ type: "scene", name: name });
      },
      sceneMeshes: true, // matc.viewMesh answers SCENE_MESH + S from the text as edited
      mesh: function (name) {
        return new Promise(function (resolve, reject) {
          if (!waiting.has(name)) waiting.set(name, []);
          waiting.get(name).push({ resolve: resolve, reject: reject });
          api.postMessage({ type: "mesh", name: name });
        });
      },
      node: function (material, name) {
        return new Promise(function (resolve, reject) {
          var key = material + "\u0000" + name;
          if (!nodes.has(key)) nodes.set(key, []);
          nodes.get(key).push({ resolve: resolve, reject: reject });
          api.postMessage({ type: "node", material: material, name: name });
        });
      },
      glsl: function () {
        return Promise.resolve(null); // the language server's documents carry it
      },
      // the extension asks the language server (matc.viewEnvironment) for the scene's data
      environment: function (url) {
        return new Promise(function (resolve, reject) {
          if (!environments.has(url)) environments.set(url, []);
          environments.get(url).push({ resolve: resolve, reject: reject });
          api.postMessage({ type: "environment", url: url });
        });
      },
      save: function (filename, text) {
        api.postMessage({ type: "saveShader", name: filename, text: text });
      },
      reveal: function (line) {
        api.postMessage({ type: "reveal", line: line });
      },
      remember: function (state) {
        api.setState(state);
      },
      recall: function () {
        return api.getState() || null;
      },
    };

    function answerNode(message) {
      var key = message.material + "\u0000" + message.name;
      var waiters = nodes.get(key) || [];
      nodes.delete(key);
      waiters.forEach(function (waiter) {
        if (message.error) waiter.reject(new Error(message.error));
        else waiter.resolve(message.program || null);
      });
    }

    function answerEnvironment(message) {
      var waiters = environments.get(message.url) || [];
      environments.delete(message.url);
      waiters.forEach(function (waiter) {
        if (message.base64) waiter.resolve(decodeBase64(message.base64));
        else waiter.reject(new Error(message.error || "no environment " + message.url));
      });
    }

    function answerMesh(message) {
      var waiters = waiting.get(message.name) || [];
      waiting.delete(message.name);
      waiters.forEach(function (waiter) {
        if (message.base64) waiter.resolve(decodeBase64(message.base64));
        else waiter.reject(new Error(message.error || "no mesh " + message.name));
      });
    }
  }

  function makeTransport(kind, boot) {
    if (kind === "embedded") return embeddedTransport(boot);
    if (kind === "vscode") return vscodeTransport();
    return serverTransport();
  }

  // ---- options: boot JSON, then the query string ----

  function readOptions(boot) {
    var query = new URLSearchParams(window.location.search);
    var transport = boot.transport || (typeof acquireVsCodeApi === "function" ? "vscode" : "server");
    var size = Array.isArray(boot.canvas) ? boot.canvas : null;
    var match = /^(\d+)x(\d+)$/.exec(query.get("size") || "");
    if (match) size = [parseInt(match[1], 10), parseInt(match[2], 10)];
    var antialias = boot.antialias !== false;
    if (query.has("aa")) antialias = !/^(0|false|no|off)$/.test(query.get("aa"));
    var mesh = query.get("mesh") || boot.mesh || "sphere";
    var meshes = meshNames(boot);
    return {
      transport: transport,
      size: size,
      antialias: antialias,
      material: query.get("material") || boot.material || null,
      mesh: meshes.indexOf(mesh) >= 0 ? mesh : "sphere",
      meshes: meshes,
      scene: query.get("scene") || boot.scene || null,
    };
  }

  // ---- the viewer ----

  function Viewer(root, boot) {
    this.root = root;
    this.boot = boot;
    this.options = readOptions(boot);
    this.transport = makeTransport(this.options.transport, boot);
    this.hooks = {
      documents: 0,
      programs: 0,
      frames: 0,
      ready: false,
      log: [],
    };
    this.scene = null; // the defaults: the first document's scene
    this.camera = null; // then a copy of the scene's, as the user moves it
    this.light = null;
    this.saved = null; // a hidden webview's camera and light, until the scene comes
    this.sceneName = null; // the written scene the shown document was built in (null: the default)
    this.sceneWanted = null; // the one picked: a document built in it is on its way
    this.sceneValues = new Map(); // light NUL field -> values the user set (a dynamic field)
    this.environmentBackground = true; // a scene's environment drawn behind the mesh
    this.meshName = this.options.mesh;
    this.meshData = new Map(); // name -> decoded arrays
    this.meshLoading = new Map(); // name -> Promise
    this.requestedMaterial = this.options.material;
    this.materialName = null;
    this.nodeName = null;
    this.paramState = new Map(); // material NUL param -> {values, default, touched}
    this.doc = null; // the last document received
    this.good = null; // the last document that compiled
    this.active = null; // what is drawn: {entry, spec, material, node, textures, fallback}
    this.want = 0; // token of the program asked for last
    this.wantDone = 0; // token of the last one put in place
    this.driverLog = null;
    this.lastError = null;
    this.waiters = [];
    this.scheduled = false;
    this.frameMs = null;
    this.lastFrameAt = 0;
    this.drawMs = 0;
  }

  Viewer.prototype.start = function () {
    this.buildUi();
    this.renderer = createRenderer(this.canvas, this.options.antialias);
    this.installHooks();
    if (!this.renderer) {
      this.showUnavailable();
      return;
    }
    this.watchContext();
    this.watchSize();
    var self = this;
    this.transport.start(
      function (doc) {
        self.receive(doc);
      },
      function (connected) {
        self.ui.disconnected.hidden = connected;
      }
    );
    this.restore();
    this.loadMesh(this.meshName);
    this.refreshStatus();
    this.schedule();
  };

  // ---- hooks for tests and benchmarks ----

  Viewer.prototype.installHooks = function () {
    var self = this;
    var hooks = this.hooks;
    hooks.state = function () {
      return self.snapshot();
    };
    hooks.capture = function () {
      if (!self.renderer) return null;
      self.drawNow();
      return self.renderer.readPixels();
    };
    hooks.measureFps = function (ms) {
      return self.measureFps(ms);
    };
    hooks.idle = function () {
      return self.idle();
    };
    hooks.setMesh = function (name) {
      self.setMesh(name);
      return self.idle();
    };
    hooks.setCamera = function (camera) {
      self.setCamera(camera);
      return self.idle();
    };
    hooks.setLight = function (light) {
      self.setLight(light);
      return self.idle();
    };
    hooks.setParam = function (name, values) {
      self.setParam(name, values);
      return self.idle();
    };
    hooks.setMaterial = function (name) {
      self.chooseMaterial(name);
      return self.idle();
    };
    hooks.setNode = function (name) {
      self.chooseNode(name || null);
      return self.idle();
    };
    hooks.setScene = function (name) {
      self.chooseScene(name || null);
      return self.idle();
    };
    hooks.setSceneLight = function (light, field, values) {
      self.setSceneValue(light, field, values);
      return self.idle();
    };
    hooks.setBackground = function (shown) {
      self.setEnvironmentBackground(shown);
      return self.idle();
    };
    window.matcViewer = hooks;
  };

  Viewer.prototype.record = function (kind) {
    var log = this.hooks.log;
    log.push({ kind: kind, at: Date.now(), generation: this.hooks.programs });
    if (log.length > LOG_KEEP) log.splice(0, log.length - LOG_KEEP);
  };

  Viewer.prototype.fail = function (message) {
    this.lastError = String(message);
    this.record("error");
    if (window.console) console.warn("matc viewer: " + this.lastError);
  };

  Viewer.prototype.snapshot = function () {
    var material = this.currentMaterial();
    var params = {};
    var self = this;
    if (material) {
      material.params.forEach(function (param) {
        params[param.name] = self.paramValues(material.name, param).slice();
      });
    }
    return {
      mesh: this.meshName,
      drawnMesh: this.drawnMesh(),
      material: this.materialName,
      node: this.nodeName,
      camera: this.camera && Object.assign({}, this.camera),
      light: this.light && copyLight(this.light),
      params: params,
      overlay: !this.ui.overlay.hidden,
      fallback: this.active ? this.active.fallback : this.checkerOnly(),
      lastError: this.lastError,
      pending: this.pending(),
      scene: this.sceneState(),
    };
  };

  Viewer.prototype.pending = function () {
    return this.want !== this.wantDone || this.meshLoading.has(this.drawnMesh()) || this.sceneWanted !== this.sceneName;
  };

  Viewer.prototype.idle = function () {
    var self = this;
    return new Promise(function (resolve) {
      if (!self.renderer) {
        resolve(); // no WebGL2: nothing will ever be drawn
        return;
      }
      self.waiters.push(resolve);
      self.schedule();
    });
  };

  Viewer.prototype.measureFps = function (ms) {
    var self = this;
    var duration = Math.max(0, Number(ms) || 1000);
    return new Promise(function (resolve) {
      var frames = 0;
      var begin = performance.now();
      function tick() {
        self.drawNow();
        frames += 1;
        var elapsed = performance.now() - begin;
        if (elapsed < duration) {
          requestAnimationFrame(tick);
        } else {
          resolve({ frames: frames, seconds: elapsed / 1000, fps: frames / (elapsed / 1000) });
        }
      }
      requestAnimationFrame(tick);
    });
  };

  // ---- documents ----

  Viewer.prototype.receive = function (doc) {
    this.hooks.documents += 1;
    this.record("document");
    if (!doc || doc.format !== "matc-view") {
      this.fail("not a matc-view document");
      return;
    }
    this.doc = doc;
    this.adoptScene(doc.scene);
    this.adoptWrittenScene(doc);
    this.pickFirstScene(doc);
    if (doc.ok) {
      this.good = doc;
      this.pickMaterial();
      this.driverLog = null;
      this.request();
    }
    this.refreshDiagnostics();
    this.refreshMaterialSelect();
    this.refreshSceneSelect();
    this.refreshSceneLights();
    this.refreshParams();
    this.refreshNodes();
    this.refreshShaderPanel();
    this.refreshStatus();
    this.schedule();
  };

  Viewer.prototype.pickMaterial = function () {
    var names = this.good.materials.map(function (m) {
      return m.name;
    });
    var name = null;
    if (this.requestedMaterial && names.indexOf(this.requestedMaterial) >= 0) name = this.requestedMaterial;
    else if (this.materialName && names.indexOf(this.materialName) >= 0) name = this.materialName;
    else name = names.length ? names[0] : null;
    this.materialName = name;
    this.syncParams();
    var material = this.currentMaterial();
    var node = this.nodeName;
    if (!material || !material.nodes.some(function (n) { return n.name === node; })) this.nodeName = null;
  };

  Viewer.prototype.currentMaterial = function () {
    if (!this.good) return null;
    var name = this.materialName;
    return this.good.materials.filter(function (m) { return m.name === name; })[0] || null;
  };

  // The preview node chosen, when the document did not carry its program.
  Viewer.prototype.missingNode = function () {
    var material = this.currentMaterial();
    var name = this.nodeName;
    if (!material || name === null) return null;
    var node = material.nodes.filter(function (n) { return n.name === name; })[0];
    return node && !node.program ? node : null;
  };

  Viewer.prototype.currentSpec = function () {
    var material = this.currentMaterial();
    if (!material) return null;
    var name = this.nodeName;
    var node = material.nodes.filter(function (n) { return n.name === name; })[0];
    return node ? node.program : material.program;
  };

  // Compile what the current material (or preview node) needs; put it in place
  // once it links and its textures are loaded, drawing the previous one meanwhile.
  Viewer.prototype.request = function () {
    var token = ++this.want;
    var self = this;
    var missing = this.missingNode();
    if (missing) {
      // The document left this node's program out: ask for it, then go on.
      this.transport.node(this.materialName, missing.name).then(
        function (program) {
          if (token !== self.want) return; // something newer was asked for meanwhile
          if (!program) {
            self.wantDone = token;
            self.fail("no program for node " + missing.name);
            return;
          }
          missing.program = program;
          self.request();
        },
        function (error) {
          if (token !== self.want) return;
          self.wantDone = token;
          self.fail(error && error.message ? error.message : String(error));
        },
      );
      return;
    }
    var spec = this.currentSpec();
    if (!spec) {
      this.wantDone = token;
      return;
    }
    var entry = this.renderer.compile(spec.vertex, spec.fragment);
    var place = {
      entry: entry,
      spec: spec,
      material: this.materialName,
      node: this.nodeName,
      textures: [],
      fallback: false,
    };
    if (entry.error) {
      place.entry = this.renderer.fallbackProgram();
      place.fallback = true;
      this.driverLog = entry.error;
      this.fail("WebGL rejected the shader: " + entry.error);
      this.install(place, token);
      return;
    }
    var loads = spec.samplers.map(function (sampler) {
      var cached = self.renderer.texture(sampler);
      place.textures.push({ name: sampler.name, unit: sampler.unit, texture: cached.texture });
      return cached.ready.then(function () {
        if (cached.error) self.fail(cached.error);
      });
    });
    if (spec.environment) loads.push(this.loadEnvironment(place, spec.environment));
    Promise.all(loads).then(function () {
      self.install(place, token);
    });
  };

  // A scene's image-based light: its cube map (loaded before the program is
  // put in place) and the background's program.
  Viewer.prototype.loadEnvironment = function (place, environment) {
    var self = this;
    var transport = this.transport;
    var cached = this.renderer.cube(environment.url, environment, function (url) {
      return transport.environment(url);
    });
    var background = this.renderer.compile(environment.background.vertex, environment.background.fragment);
    if (background.error) this.fail("WebGL rejected the background's shader: " + background.error);
    place.environment = { name: environment.sampler, unit: environment.unit, texture: cached.texture, spec: environment, background: background };
    return cached.ready.then(function () {
      if (cached.error) self.fail(cached.error);
    });
  };

  Viewer.prototype.install = function (place, token) {
    if (token !== this.want) return; // something newer was asked for meanwhile
    this.active = place;
    this.wantDone = token;
    this.hooks.programs += 1;
    if (!place.fallback) this.driverLog = null;
    this.prune();
    this.refreshDiagnostics();
    this.refreshLightNote();
    this.refreshStatus();
    this.schedule();
  };

  Viewer.prototype.prune = function () {
    var keepPrograms = [this.active.entry];
    if (this.active.environment) keepPrograms.push(this.active.environment.background);
    var keepUrls = [];
    var renderer = this.renderer;
    function keep(spec) {
      spec.samplers.forEach(function (s) {
        keepUrls.push(s.url);
      });
      if (spec.environment) keepUrls.push(spec.environment.url);
    }
    (this.good ? this.good.materials : []).forEach(function (material) {
      keep(material.program);
      material.nodes.forEach(function (node) {
        if (node.program) keep(node.program);
      });
    });
    if (this.active.spec) keep(this.active.spec);
    renderer.prune(keepPrograms, keepUrls);
  };

  // ---- params: values per material and name, surviving reloads ----

  Viewer.prototype.paramKey = function (material, name) {
    return material + "\u0000" + name;
  };

  Viewer.prototype.syncParams = function () {
    var material = this.currentMaterial();
    if (!material) return;
    var self = this;
    material.params.forEach(function (param) {
      var key = self.paramKey(material.name, param.name);
      var state = self.paramState.get(key);
      if (!state || state.values.length !== param.default.length) {
        self.paramState.set(key, { values: param.default.slice(), default: param.default.slice(), touched: false });
      } else {
        if (!state.touched) state.values = param.default.slice();
        state.default = param.default.slice();
      }
    });
  };

  Viewer.prototype.paramValues = function (materialName, param) {
    var state = this.paramState.get(this.paramKey(materialName, param.name));
    return state ? state.values : param.default;
  };

  Viewer.prototype.setParam = function (name, values, fromControl) {
    var material = this.currentMaterial();
    if (!material) return;
    var param = material.params.filter(function (p) { return p.name === name; })[0];
    if (!param) {
      this.fail("no param " + name + " in " + material.name);
      return;
    }
    var list = Array.isArray(values) ? values.slice() : [values];
    while (list.length < param.width) list.push(param.default[list.length]);
    var state = this.paramState.get(this.paramKey(material.name, name));
    state.values = list.slice(0, param.width).map(Number);
    state.touched = true;
    var control = this.ui.paramControls.get(name);
    if (control && control !== fromControl) control.show(state.values);
    if (control) control.mark(true);
    this.schedule();
  };

  Viewer.prototype.resetParam = function (name) {
    var material = this.currentMaterial();
    var state = material && this.paramState.get(this.paramKey(material.name, name));
    if (!state) return;
    state.values = state.default.slice();
    state.touched = false;
    var control = this.ui.paramControls.get(name);
    if (control) {
      control.show(state.values);
      control.mark(false);
    }
    this.schedule();
  };

  // ---- mesh, camera, light ----

  Viewer.prototype.loadMesh = function (name) {
    if (this.meshData.has(name) || this.meshLoading.has(name)) return;
    var self = this;
    var loading = this.transport
      .mesh(name)
      .then(function (buffer) {
        self.meshData.set(name, decodeMesh(buffer));
      })
      .catch(function (error) {
        self.fail("mesh " + name + ": " + (error && error.message ? error.message : error));
      })
      .then(function () {
        self.meshLoading.delete(name);
        self.refreshStatus();
        self.schedule();
      });
    this.meshLoading.set(name, loading);
  };

  Viewer.prototype.setMesh = function (name) {
    if (this.options.meshes.indexOf(name) < 0) {
      this.fail("no mesh " + name);
      return;
    }
    this.meshName = name;
    this.loadMesh(name);
    this.ui.meshButtons.forEach(function (button) {
      button.setAttribute("aria-pressed", String(button.getAttribute("data-mesh") === name));
    });
    this.remember();
    this.refreshStatus();
    this.schedule();
  };

  function copyLight(light) {
    return {
      color: light.color.slice(),
      diffuse: light.diffuse,
      ambient: light.ambient,
      direction: light.direction.slice(),
    };
  }

  // The first document's scene is the defaults; a saved camera and light go over them.
  Viewer.prototype.adoptScene = function (scene) {
    if (this.scene || !scene) return;
    this.scene = scene;
    this.camera = Object.assign({}, scene.camera);
    this.light = copyLight(scene.light);
    this.applySaved();
    this.showLight();
  };

  Viewer.prototype.resetCamera = function () {
    if (this.scene) this.setCamera(this.scene.camera);
  };

  Viewer.prototype.resetLight = function () {
    if (this.scene) this.setLight(this.scene.light);
  };

  Viewer.prototype.setCamera = function (camera) {
    var c = this.camera;
    if (!c) return;
    if (camera.yaw !== undefined) c.yaw = Number(camera.yaw);
    if (camera.pitch !== undefined) c.pitch = clamp(Number(camera.pitch), -89, 89);
    if (camera.distance !== undefined) c.distance = clamp(Number(camera.distance), 1.2, 20);
    if (camera.fov !== undefined) c.fov = clamp(Number(camera.fov), 10, 120);
    this.remember();
    this.schedule();
  };

  Viewer.prototype.setLight = function (light) {
    var l = this.light;
    if (!l) return;
    if (light.color !== undefined) l.color = (typeof light.color === "string" ? fromHex(light.color) : light.color.slice(0, 3)).map(Number);
    if (light.diffuse !== undefined) l.diffuse = Number(light.diffuse);
    if (light.ambient !== undefined) l.ambient = Number(light.ambient);
    if (light.direction !== undefined) l.direction = light.direction.slice(0, 3).map(Number);
    if (light.yaw !== undefined || light.pitch !== undefined) {
      var angles = lightAngles(l.direction);
      var yaw = light.yaw !== undefined ? Number(light.yaw) : angles.yaw;
      var pitch = light.pitch !== undefined ? Number(light.pitch) : angles.pitch;
      l.direction = lightDirection(yaw, pitch);
    }
    this.showLight();
    this.remember();
    this.schedule();
  };

  function lightAngles(d) {
    var length = Math.hypot(d[0], d[1], d[2]) || 1;
    return {
      yaw: (Math.atan2(d[0], d[2]) * 180) / Math.PI,
      pitch: (Math.asin(clamp(d[1] / length, -1, 1)) * 180) / Math.PI,
    };
  }

  function lightDirection(yaw, pitch) {
    var y = (yaw * Math.PI) / 180;
    var p = (pitch * Math.PI) / 180;
    return [Math.cos(p) * Math.sin(y), Math.sin(p), Math.cos(p) * Math.cos(y)];
  }

  // the camera, mesh and light outlive a hidden VS Code webview
  Viewer.prototype.remember = function () {
    var saved = this.saved || {};
    this.transport.remember({
      camera: this.camera || saved.camera,
      light: this.light || saved.light,
      mesh: this.meshName,
    });
  };

  Viewer.prototype.restore = function () {
    var saved = this.transport.recall();
    if (!saved) return;
    this.saved = saved;
    this.applySaved();
    if (saved.mesh && this.options.meshes.indexOf(saved.mesh) >= 0) this.setMesh(saved.mesh);
  };

  Viewer.prototype.applySaved = function () {
    var saved = this.saved;
    if (!saved || !this.scene) return;
    this.saved = null;
    if (saved.camera) this.setCamera(saved.camera);
    if (saved.light) this.setLight(saved.light);
  };

  // ---- drawing, on demand ----

  Viewer.prototype.schedule = function () {
    if (this.scheduled || !this.renderer) return;
    this.scheduled = true;
    var self = this;
    requestAnimationFrame(function (now) {
      self.scheduled = false;
      if (self.lastFrameAt && now - self.lastFrameAt < 100) {
        var interval = now - self.lastFrameAt;
        self.frameMs = self.frameMs === null ? interval : self.frameMs * 0.8 + interval * 0.2;
      }
      self.lastFrameAt = now;
      self.drawNow();
    });
  };

  // The mesh drawn: the written scene's own file where it names one (and no
  // --mesh FILE replaces it), else the one picked.
  Viewer.prototype.drawnMesh = function () {
    var scene = this.writtenScene();
    var own = scene && scene.mesh_file && !this.boot.mesh_file && this.transport.sceneMeshes;
    return own ? SCENE_MESH + scene.name + ":" + scene.mesh_file : this.meshName;
  };

  Viewer.prototype.frame = function () {
    var active = this.active;
    var drawn = this.drawnMesh();
    var data = this.meshData.get(drawn);
    var mesh = data ? this.renderer.mesh(drawn, data) : null;
    if (!mesh) {
      // the previous mesh, while the new one loads
      mesh = this.shownMesh ? this.renderer.mesh(this.shownMesh, this.meshData.get(this.shownMesh)) : null;
    } else {
      this.shownMesh = drawn;
    }
    var width = this.canvas.width;
    var height = this.canvas.height;
    var uniforms = sceneUniforms(this.camera, this.light, width / Math.max(1, height), this.orthographic());
    if (active && !active.fallback) {
      var material = this.good ? this.good.materials.filter(function (m) { return m.name === active.material; })[0] : null;
      var self = this;
      active.spec.uniforms.forEach(function (u) {
        var param = material && material.params.filter(function (p) { return p.name === u.param; })[0];
        uniforms[u.name] = [u.type, param ? self.paramValues(material.name, param) : u.default];
      });
      (active.spec.scene_uniforms || []).forEach(function (u) {
        uniforms[u.name] = [u.type, self.sceneValue(u.light, u.field) || u.default];
      });
    }
    var environment = active && !active.fallback && active.environment ? this.environmentFrame(active.environment, uniforms, width / Math.max(1, height)) : null;
    return {
      background: this.scene.background,
      entry: active ? active.entry : this.checkerOnly() ? this.renderer.fallbackProgram() : null,
      uniforms: uniforms,
      textures: active && !active.fallback ? active.textures : [],
      mesh: mesh,
      blend: !!(active && !active.fallback && active.spec.blend && active.spec.blend.mode === "translucent"),
      environment: environment,
    };
  };

  // EnvironmentMatrix from the orbit camera and the rotation control, and the
  // background (its scale: the intensity and 2^exposure the page has now).
  Viewer.prototype.environmentFrame = function (bound, uniforms, aspect) {
    var spec = bound.spec;
    var rotation = this.sceneValue(null, "environment_rotation");
    var turn = environmentMatrix(this.camera, rotation ? rotation[0] : spec.rotation);
    uniforms[spec.matrix] = ["mat3", turn];
    var background = null;
    if (this.environmentBackground && !bound.background.error) {
      var intensity = this.sceneDynamic(null, "environment_intensity") ? this.sceneValue(null, "environment_intensity")[0] : spec.intensity;
      var exposure = this.sceneDynamic(null, "exposure") ? this.sceneValue(null, "exposure")[0] : spec.exposure;
      var scale = intensity * Math.pow(2, Math.min(Math.max(exposure, -160), 127));
      var inverseProjection = columnMajor(inverse(projection(this.camera, aspect, this.orthographic())), 4);
      background = {
        entry: bound.background,
        uniforms: {
          InverseProjection: ["mat4", inverseProjection],
          EnvironmentMatrix: ["mat3", turn],
          Scale: ["float", [scale]],
        },
      };
    }
    return { name: bound.name, unit: bound.unit, texture: bound.texture, background: background };
  };

  // A document came but nothing has ever compiled: the checker, not an empty view.
  Viewer.prototype.checkerOnly = function () {
    return !this.active && !!this.doc && !this.doc.ok;
  };

  Viewer.prototype.drawNow = function () {
    if (!this.renderer || this.lost) return;
    this.fitCanvas();
    var begin = performance.now();
    var drawn = false;
    try {
      drawn = !!this.scene && this.renderer.draw(this.frame()); // nothing to draw before a document
    } catch (error) {
      this.fail(error && error.message ? error.message : error);
    }
    this.drawMs = performance.now() - begin;
    this.placeGizmos();
    this.hooks.frames += 1;
    this.record("frame");
    if (drawn && this.active && !this.active.fallback) this.hooks.ready = true;
    this.ui.loading.hidden = drawn || !!this.good || !!(this.doc && !this.doc.ok);
    this.refreshTiming();
    if (!this.pending() && this.waiters.length) {
      var waiters = this.waiters;
      this.waiters = [];
      waiters.forEach(function (resolve) {
        resolve();
      });
    }
  };

  Viewer.prototype.fitCanvas = function () {
    var canvas = this.canvas;
    var size = this.options.size;
    var width, height;
    if (size) {
      width = size[0];
      height = size[1];
    } else {
      var ratio = window.devicePixelRatio || 1;
      width = Math.max(1, Math.round(this.ui.stage.clientWidth * ratio));
      height = Math.max(1, Math.round(this.ui.stage.clientHeight * ratio));
    }
    if (canvas.width !== width) canvas.width = width;
    if (canvas.height !== height) canvas.height = height;
  };

  Viewer.prototype.watchSize = function () {
    var self = this;
    if (this.options.size) {
      this.canvas.style.width = this.options.size[0] + "px";
      this.canvas.style.height = this.options.size[1] + "px";
      this.ui.stage.classList.add("matc-fixed");
      return;
    }
    if (typeof ResizeObserver === "function") {
      new ResizeObserver(function () {
        self.schedule();
      }).observe(this.ui.stage);
    }
    window.addEventListener("resize", function () {
      self.schedule();
    });
  };

  Viewer.prototype.watchContext = function () {
    var self = this;
    this.canvas.addEventListener("webglcontextlost", function (event) {
      event.preventDefault();
      self.lost = true;
      self.fail("the WebGL context was lost");
    });
    this.canvas.addEventListener("webglcontextrestored", function () {
      self.lost = false;
      self.renderer.reset();
      self.shownMesh = null;
      self.active = null;
      self.request();
      self.schedule();
    });
  };

  // ---- written scenes: the picker, the lights' controls and gizmos ----
  //
  // doc.scenes lists the scenes the file (and its imports) writes; doc.scene_name
  // is the one this document was built in (null: the default, the seed's light).
  // Picking one asks the transport for documents built in it; a dynamic field is
  // a uniform of the program (spec.scene_uniforms), set here every frame, so
  // moving a dynamic light rebuilds nothing. Positions are eye space: a light
  // rides with the camera, as the seed's does.

  Viewer.prototype.orthographic = function () {
    var scene = this.writtenScene();
    return !!scene && scene.camera === "orthographic";
  };

  Viewer.prototype.writtenScene = function () {
    var name = this.sceneName;
    var scenes = (this.doc && this.doc.scenes) || [];
    return name === null ? null : scenes.filter(function (s) { return s.name === name; })[0] || null;
  };

  // A document with errors keeps the scene shown (the page keeps its last good
  // programs); a good one says which scene it was built in.
  Viewer.prototype.adoptWrittenScene = function (doc) {
    var name = doc.scene_name || null;
    if (!doc.ok) {
      // The scene picked cannot draw this file (its diagnostics say why): the
      // switch is done, the overlay shows them over the last good programs.
      if (name !== null && name === this.sceneWanted) this.sceneName = name;
      return;
    }
    if (name !== this.sceneName) this.sceneValues = new Map(); // another scene: its own values
    // A page that asked for none gets a scene's documents: a VS Code webview
    // reloaded while its panel kept the scene picked. It is the scene shown.
    if (name !== null && this.sceneName === null && this.sceneWanted === null) this.sceneWanted = name;
    this.sceneName = name;
    this.loadMesh(this.drawnMesh()); // a scene's own mesh file, fetched once
    var wanted = this.sceneWanted;
    if (wanted !== null && name === null && !(doc.scenes || []).some(function (s) { return s.name === wanted; })) {
      // a save removed the scene picked: the server sent the default's document
      this.sceneWanted = null;
      if (this.transport.scene) this.transport.scene(null);
    }
  };

  // The scene asked for at start (?scene=NAME), once a document lists it.
  Viewer.prototype.pickFirstScene = function (doc) {
    var name = this.options.scene;
    if (!name || this.firstScenePicked || !doc.ok) return;
    this.firstScenePicked = true;
    if ((doc.scenes || []).some(function (s) { return s.name === name; })) this.chooseScene(name);
    else this.fail("no scene " + name + " in this file");
  };

  Viewer.prototype.chooseScene = function (name) {
    if (!this.transport.scene) {
      this.fail("this page cannot switch scenes");
      return;
    }
    var scenes = (this.doc && this.doc.scenes) || [];
    if (name !== null && !scenes.some(function (s) { return s.name === name; })) {
      this.fail("no scene " + name);
      return;
    }
    if (name === this.sceneWanted) return;
    this.sceneWanted = name;
    this.transport.scene(name);
    this.refreshStatus();
  };

  function sceneKey(light, field) {
    return (light === null ? "" : light) + "\u0000" + field;
  }

  // A field's value: the user's, else the written one (null: no such field).
  Viewer.prototype.sceneValue = function (light, field) {
    var set = this.sceneValues.get(sceneKey(light, field));
    if (set) return set;
    var written = this.sceneField(light, field);
    return written ? written.value : null;
  };

  // A scene's own dynamic values: the ambient, the exposure, the environment's
  // fields (`environment_NAME`; the rotation is always the page's: it goes into
  // EnvironmentMatrix, which the page sets every frame).
  function sceneSetting(scene, field) {
    if (field === "ambient" || field === "exposure") return scene[field];
    var environment = scene.environment;
    if (!environment || field.indexOf("environment_") !== 0) return null;
    var name = field.slice("environment_".length);
    var found = environment.fields.filter(function (f) { return f.name === name; })[0];
    if (!found) return null;
    return name === "rotation" ? Object.assign({}, found, { dynamic: true }) : found;
  }

  Viewer.prototype.sceneDynamic = function (light, field) {
    var spec = this.sceneField(light, field);
    return !!spec && !!spec.dynamic;
  };

  Viewer.prototype.sceneField = function (light, field) {
    var scene = this.writtenScene();
    if (!scene) return null;
    if (light === null) return sceneSetting(scene, field);
    var found = scene.lights.filter(function (l) { return l.name === light; })[0];
    return found ? found.fields.filter(function (f) { return f.name === field; })[0] || null : null;
  };

  Viewer.prototype.setSceneValue = function (light, field, values, fromControl) {
    var spec = this.sceneField(light, field);
    if (!spec || !spec.dynamic) {
      this.fail((light || "the ambient") + "." + field + " is not a dynamic field of this scene");
      return;
    }
    var list = (Array.isArray(values) ? values : [values]).slice(0, spec.value.length).map(Number);
    while (list.length < spec.value.length) list.push(spec.value[list.length]);
    this.sceneValues.set(sceneKey(light, field), list);
    var control = this.ui.sceneControls.get(sceneKey(light, field));
    if (control && control !== fromControl) control.show(list);
    this.schedule();
  };

  Viewer.prototype.sceneState = function () {
    var scene = this.writtenScene();
    var self = this;
    var values = {};
    if (scene) {
      scene.lights.forEach(function (light) {
        values[light.name] = {};
        light.fields.forEach(function (f) {
          values[light.name][f.name] = self.sceneValue(light.name, f.name).slice();
        });
      });
    }
    var settings = {};
    ["exposure", "environment_intensity", "environment_rotation"].forEach(function (field) {
      if (scene && self.sceneField(null, field)) settings[field] = self.sceneValue(null, field).slice();
    });
    return {
      name: this.sceneName,
      wanted: this.sceneWanted,
      values: values,
      settings: settings, // the scene's own values: exposure, the environment's
      environment: !!(this.active && this.active.environment),
      background: this.environmentBackground,
      gizmos: Array.prototype.map.call(this.ui.gizmos.children, function (g) {
        return {
          light: g.getAttribute("data-light"),
          dynamic: g.classList.contains("matc-gizmo-dynamic"),
          visible: !g.hidden,
          x: parseFloat(g.style.left) || 0,
          y: parseFloat(g.style.top) || 0,
        };
      }),
    };
  };

  Viewer.prototype.buildSceneSection = function () {
    this.ui.sceneControls = new Map();
    this.ui.sceneLights = h("div", { class: "matc-params", id: "scene-lights" });
    this.ui.sceneSection = section("Scene lights", [this.ui.sceneLights]);
    this.ui.sceneSection.hidden = true;
    return this.ui.sceneSection;
  };

  Viewer.prototype.refreshSceneSelect = function () {
    var ui = this.ui;
    var scenes = (this.doc && this.doc.scenes) || [];
    ui.sceneRow.hidden = !scenes.length || !this.transport.scene;
    var names = [""].concat(scenes.map(function (s) { return s.name; }));
    var shown = Array.prototype.map.call(ui.sceneSelect.options, function (o) { return o.value; });
    if (shown.join("\u0000") !== names.join("\u0000")) {
      ui.sceneSelect.textContent = "";
      names.forEach(function (name) {
        ui.sceneSelect.appendChild(h("option", { value: name, text: name || "default (one light)" }));
      });
    }
    ui.sceneSelect.value = this.sceneWanted === null ? "" : this.sceneWanted;
  };

  var AXES = ["x", "y", "z"];

  // One control per dynamic field, from its width (the scene table's): a colour
  // picker, three sliders for a position or direction, one for a number.
  Viewer.prototype.sceneControl = function (light, f) {
    var self = this;
    var key = sceneKey(light, f.name);
    var id = "light-" + (light === null ? "" : light) + "-" + f.name;
    var control;
    var rows;
    if (f.color) {
      var picker = h("input", { type: "color", id: id });
      picker.addEventListener("input", function () {
        self.setSceneValue(light, f.name, fromHex(picker.value), control);
      });
      rows = [h("label", { class: "matc-row" }, [h("span", { class: "matc-label", text: f.name }), h("span", { class: "matc-swatch" }, [picker])])];
      control = { show: function (v) { picker.value = toHex(v); } };
    } else {
      var sliders = f.value.map(function (v, k) {
        var name = f.label || f.name;
        var label = f.value.length === 1 ? name : name + " " + AXES[k];
        var low = f.low !== null ? f.low : -Math.max(10, Math.abs(v) * 2);
        var high = f.high !== null ? f.high : Math.max(10, Math.abs(v) * 2);
        return rangeRow(label, f.value.length === 1 ? id : id + "-" + AXES[k], low, high, 0.01, v, format, function () {
          self.setSceneValue(light, f.name, sliders.map(function (s) { return s.value(); }), control);
        });
      });
      rows = sliders.map(function (s) { return s.row; });
      control = { show: function (v) { sliders.forEach(function (s, k) { s.show(v[k]); }); } };
    }
    control.show(this.sceneValue(light, f.name));
    this.ui.sceneControls.set(key, control);
    return rows;
  };

  Viewer.prototype.refreshSceneLights = function () {
    var ui = this.ui;
    var scene = this.writtenScene();
    var key = scene ? JSON.stringify(scene) : "";
    ui.sceneSection.hidden = !scene;
    if (ui.sceneLightsKey === key) return;
    ui.sceneLightsKey = key;
    ui.sceneLights.textContent = "";
    ui.sceneControls = new Map();
    ui.gizmos.textContent = "";
    if (!scene) return;
    var self = this;
    scene.lights.forEach(function (light) {
      var head = h("div", { class: "matc-param-head" }, [
        h("span", { class: "matc-param-name", text: light.name }),
        h("span", { class: "matc-type", text: light.kind + (light.dynamic ? "" : " · fixed") }),
      ]);
      var rows = [];
      light.fields.forEach(function (f) {
        if (f.dynamic) rows = rows.concat(self.sceneControl(light.name, f));
      });
      ui.sceneLights.appendChild(h("div", { class: "matc-param", "data-light": light.name }, [head].concat(rows)));
      if (light.fields.some(function (f) { return f.name === "position"; })) ui.gizmos.appendChild(self.gizmo(light));
    });
    if (scene.ambient.dynamic) {
      ui.sceneLights.appendChild(h("div", { class: "matc-param" }, [h("span", { class: "matc-param-name", text: "ambient" })].concat(this.sceneControl(null, { name: "ambient", value: scene.ambient.value, dynamic: true, color: true, low: 0, high: 1 }))));
    }
    if (scene.environment) ui.sceneLights.appendChild(this.environmentControls(scene.environment));
    if (scene.exposure && scene.exposure.dynamic) {
      var exposure = { name: "exposure", label: "exposure (stops)", value: scene.exposure.value, dynamic: true, color: false, low: -10, high: 10 };
      ui.sceneLights.appendChild(h("div", { class: "matc-param", "data-setting": "exposure" }, [h("span", { class: "matc-param-name", text: "exposure" })].concat(this.sceneControl(null, exposure))));
    }
  };

  // The environment's block: the rotation (always live: EnvironmentMatrix), the
  // intensity where it is dynamic (a uniform), and the background toggle.
  Viewer.prototype.environmentControls = function (environment) {
    var self = this;
    var rows = [];
    environment.fields.forEach(function (f) {
      var field = "environment_" + f.name;
      if (!self.sceneDynamic(null, field)) return;
      rows = rows.concat(self.sceneControl(null, Object.assign({}, f, { name: field, label: f.name, dynamic: true })));
    });
    var toggle = h("input", { type: "checkbox", id: "environment-background" });
    toggle.checked = this.environmentBackground;
    toggle.addEventListener("change", function () {
      self.setEnvironmentBackground(toggle.checked);
    });
    rows.push(h("label", { class: "matc-row" }, [h("span", { class: "matc-label", text: "background" }), toggle]));
    var head = h("div", { class: "matc-param-head" }, [
      h("span", { class: "matc-param-name", text: "environment" }),
      h("span", { class: "matc-type", text: environment.source }),
    ]);
    return h("div", { class: "matc-param", "data-setting": "environment" }, [head].concat(rows));
  };

  Viewer.prototype.setEnvironmentBackground = function (shown) {
    this.environmentBackground = !!shown;
    var toggle = document.getElementById("environment-background");
    if (toggle) toggle.checked = this.environmentBackground;
    this.schedule();
  };

  // A point or spot light's place on the canvas: a dot; a dynamic one drags
  // (across the view, at its depth), a constant one stays where it was written.
  Viewer.prototype.gizmo = function (light) {
    var movable = light.fields.some(function (f) { return f.name === "position" && f.dynamic; });
    var dot = h("div", {
      class: "matc-gizmo " + (movable ? "matc-gizmo-dynamic" : "matc-gizmo-fixed"),
      "data-light": light.name,
      title: light.name + " (" + light.kind + (movable ? ", drag to move" : ", fixed") + ")",
    });
    if (!movable) return dot;
    var self = this;
    var drag = null;
    dot.addEventListener("pointerdown", function (event) {
      drag = event.pointerId;
      dot.setPointerCapture(event.pointerId);
      event.preventDefault();
      event.stopPropagation();
    });
    dot.addEventListener("pointermove", function (event) {
      if (drag !== event.pointerId) return;
      var rect = self.canvas.getBoundingClientRect();
      self.moveLightTo(light.name, (event.clientX - rect.left) / rect.width, (event.clientY - rect.top) / rect.height);
    });
    function end(event) {
      if (drag !== event.pointerId) return;
      drag = null;
      if (dot.hasPointerCapture(event.pointerId)) dot.releasePointerCapture(event.pointerId);
    }
    dot.addEventListener("pointerup", end);
    dot.addEventListener("pointercancel", end);
    return dot;
  };

  // The camera's projection of an eye-space point: [x, y] in 0..1 of the canvas
  // (y down), or null behind the camera.
  Viewer.prototype.projectEye = function (p) {
    var aspect = this.canvas.width / Math.max(1, this.canvas.height);
    var m = projection(this.camera, aspect, this.orthographic());
    var w = m[12] * p[0] + m[13] * p[1] + m[14] * p[2] + m[15];
    if (w <= 1e-6) return null;
    var x = (m[0] * p[0] + m[1] * p[1] + m[2] * p[2] + m[3]) / w;
    var y = (m[4] * p[0] + m[5] * p[1] + m[6] * p[2] + m[7]) / w;
    return [x * 0.5 + 0.5, 0.5 - y * 0.5];
  };

  Viewer.prototype.moveLightTo = function (light, u, v) {
    var p = this.sceneValue(light, "position");
    if (!p || !this.camera) return;
    var depth = Math.min(-0.2, p[2]); // in front of the camera: -z is forward
    var aspect = this.canvas.width / Math.max(1, this.canvas.height);
    var f = 1 / Math.tan((this.camera.fov * Math.PI) / 360);
    var reach = this.orthographic() ? this.camera.distance : -depth; // the half-height over f
    var x = ((u - 0.5) * 2 * reach * aspect) / f;
    var y = ((0.5 - v) * 2 * reach) / f;
    this.setSceneValue(light, "position", [x, y, depth]);
  };

  Viewer.prototype.placeGizmos = function () {
    var self = this;
    var stage = this.ui.stage;
    Array.prototype.forEach.call(this.ui.gizmos.children, function (dot) {
      var at = self.camera && self.projectEye(self.sceneValue(dot.getAttribute("data-light"), "position"));
      dot.hidden = !at;
      if (!at) return;
      var rect = self.canvas.getBoundingClientRect();
      var base = stage.getBoundingClientRect();
      dot.style.left = (rect.left - base.left + at[0] * rect.width).toFixed(1) + "px";
      dot.style.top = (rect.top - base.top + at[1] * rect.height).toFixed(1) + "px";
    });
  };

  // ---- the page ----

  Viewer.prototype.buildUi = function () {
    var ui = (this.ui = { paramControls: new Map() });
    this.canvas = h("canvas", { id: "matc-canvas", tabindex: "0", "aria-label": "3D preview" });
    ui.loading = h("div", { class: "matc-loading", text: "Loading…" });
    ui.overlay = h("div", { class: "matc-overlay", id: "matc-overlay", hidden: true, role: "alert" });
    ui.disconnected = h("div", { class: "matc-badge matc-badge-off", id: "matc-disconnected", hidden: true }, [
      h("span", { class: "matc-dot" }),
      "disconnected — retrying",
    ]);
    ui.warnings = h("button", { class: "matc-badge matc-badge-warn", id: "matc-warnings", type: "button", hidden: true, "aria-expanded": "false" });
    ui.warningList = h("div", { class: "matc-warning-list", id: "matc-warning-list", hidden: true });
    ui.warnings.addEventListener("click", function () {
      var open = ui.warningList.hidden;
      ui.warningList.hidden = !open;
      ui.warnings.setAttribute("aria-expanded", String(open));
    });
    ui.status = h("div", { class: "matc-status", id: "matc-status" });
    ui.hint = h("div", { class: "matc-hint", text: "drag rotate · right-drag dolly · wheel field of view · double-click reset" });
    ui.shaderPanel = this.buildShaderPanel();
    ui.gizmos = h("div", { class: "matc-gizmos", id: "matc-gizmos" });
    ui.stage = h("div", { class: "matc-stage" }, [
      this.canvas,
      ui.gizmos,
      ui.loading,
      h("div", { class: "matc-badges" }, [ui.disconnected, ui.warnings]),
      ui.warningList,
      ui.overlay,
      ui.hint,
      ui.status,
      ui.shaderPanel,
    ]);
    var sidebar = h("aside", { class: "matc-sidebar" }, [
      this.buildHeader(),
      this.buildMeshSection(),
      this.buildLightSection(),
      this.buildSceneSection(),
      this.buildParamSection(),
      this.buildNodeSection(),
      this.buildShaderSection(),
    ]);
    this.root.classList.add("matc-viewer");
    this.root.textContent = "";
    this.root.appendChild(ui.stage);
    this.root.appendChild(sidebar);
    this.bindCanvas();
  };

  function section(title, children, action) {
    var head = h("div", { class: "matc-section-head" }, [h("h2", { text: title }), action || null]);
    return h("section", { class: "matc-section" }, [head].concat(children));
  }

  Viewer.prototype.buildHeader = function () {
    var self = this;
    var ui = this.ui;
    ui.title = h("div", { class: "matc-title" }, [h("span", { class: "matc-logo", text: "matc" }), h("span", { class: "matc-file", id: "matc-file", text: "" })]);
    ui.materialSelect = h("select", { id: "material-select", "aria-label": "Material" });
    ui.materialSelect.addEventListener("change", function () {
      self.chooseMaterial(ui.materialSelect.value);
    });
    ui.materialRow = h("label", { class: "matc-row matc-material-row", hidden: true }, [h("span", { class: "matc-label", text: "Material" }), ui.materialSelect]);
    ui.sceneSelect = h("select", { id: "scene-select", "aria-label": "Scene" });
    ui.sceneSelect.addEventListener("change", function () {
      self.chooseScene(ui.sceneSelect.value || null);
    });
    ui.sceneRow = h("label", { class: "matc-row matc-material-row", hidden: true }, [h("span", { class: "matc-label", text: "Scene" }), ui.sceneSelect]);
    return h("header", { class: "matc-header" }, [ui.title, ui.materialRow, ui.sceneRow]);
  };

  var MESH_ICONS = {
    sphere: "M2 8a6 6 0 1 0 12 0a6 6 0 1 0-12 0M2 8c0 1.4 2.7 2.4 6 2.4s6-1 6-2.4M8 2c-1.6 0-2.8 2.7-2.8 6s1.2 6 2.8 6",
    cube: "M8 1.8 13.5 5v6L8 14.2 2.5 11V5ZM2.5 5 8 8.2 13.5 5M8 8.2v6",
    cylinder: "M3 4v8c0 1.1 2.2 2 5 2s5-.9 5-2V4M3 4c0 1.1 2.2 2 5 2s5-.9 5-2-2.2-2-5-2-5 .9-5 2Z",
    teapot: "M3.5 7.5h9c0 3-2 5-4.5 5s-4.5-2-4.5-5ZM5.5 7.5C5.8 5.9 6.8 5 8 5s2.2.9 2.5 2.5M8 5V3.6M12.3 8.6l2.2-2.3M3.7 8.4C2 7.6 1.2 9.4 2.3 10.4c.5.5 1.2.6 1.9.4",
    plane: "M4.5 4.5h9.5l-2.5 7H2Z",
    file: "M4 1.5h5.5L12.5 4.5v10H4ZM9.5 1.5v3h3M6 8.5l2-1.2 2 1.2v2.3l-2 1.2-2-1.2Z",
  };

  Viewer.prototype.buildMeshSection = function () {
    var self = this;
    this.ui.meshButtons = this.options.meshes.map(function (name) {
      var label = name === FILE_MESH ? self.boot.mesh_file : name;
      return h(
        "button",
        {
          type: "button",
          class: "matc-mesh",
          "data-mesh": name,
          "aria-pressed": String(name === self.meshName),
          title: label,
          onclick: function () {
            self.setMesh(name);
          },
        },
        [svgIcon(MESH_ICONS[name]), h("span", { text: label })]
      );
    });
    var reset = h("button", {
      type: "button",
      class: "matc-link-button",
      id: "reset-camera",
      text: "Reset view",
      onclick: function () {
        self.resetCamera();
      },
    });
    return section("Mesh", [h("div", { class: "matc-meshes", role: "group", "aria-label": "Mesh" }, this.ui.meshButtons)], reset);
  };

  function rangeRow(label, id, min, max, step, value, formatValue, onInput) {
    var input = h("input", { type: "range", id: id, min: min, max: max, step: step });
    input.value = String(value);
    var shown = h("output", { class: "matc-value", for: id, text: formatValue(value) });
    input.addEventListener("input", function () {
      var v = parseFloat(input.value);
      shown.textContent = formatValue(v);
      onInput(v);
    });
    var row = h("label", { class: "matc-row" }, [h("span", { class: "matc-label", text: label }), input, shown]);
    return {
      row: row,
      show: function (v) {
        input.value = String(v);
        shown.textContent = formatValue(v);
      },
      value: function () {
        return parseFloat(input.value);
      },
    };
  }

  function degrees(v) {
    return Math.round(v) + "°";
  }

  Viewer.prototype.buildLightSection = function () {
    var self = this;
    var ui = this.ui;
    // built before the first document: showLight fills in the scene's values
    ui.lightColor = h("input", { type: "color", id: "light-color" });
    ui.lightColorText = h("output", { class: "matc-value", for: "light-color" });
    ui.lightColor.addEventListener("input", function () {
      self.setLight({ color: fromHex(ui.lightColor.value) });
    });
    ui.lightDiffuse = rangeRow("Diffuse", "light-diffuse", 0, 2, 0.01, 0, format, function (v) {
      self.setLight({ diffuse: v });
    });
    ui.lightAmbient = rangeRow("Ambient", "light-ambient", 0, 1, 0.01, 0, format, function (v) {
      self.setLight({ ambient: v });
    });
    ui.lightYaw = rangeRow("Yaw", "light-yaw", -180, 180, 1, 0, degrees, function (v) {
      self.setLight({ yaw: v });
    });
    ui.lightPitch = rangeRow("Pitch", "light-pitch", -90, 90, 1, 0, degrees, function (v) {
      self.setLight({ pitch: v });
    });
    ui.lightNote = h("p", { class: "matc-note", hidden: true, text: "Unlit: the light does not reach this view." });
    var reset = h("button", {
      type: "button",
      class: "matc-link-button",
      id: "reset-light",
      text: "Reset",
      onclick: function () {
        self.resetLight();
      },
    });
    ui.lightSection = section("Light", [
      h("label", { class: "matc-row" }, [h("span", { class: "matc-label", text: "Colour" }), h("span", { class: "matc-swatch" }, [ui.lightColor]), ui.lightColorText]),
      ui.lightDiffuse.row,
      ui.lightAmbient.row,
      ui.lightYaw.row,
      ui.lightPitch.row,
      ui.lightNote,
    ], reset);
    return ui.lightSection;
  };

  Viewer.prototype.showLight = function () {
    var ui = this.ui;
    var angles = lightAngles(this.light.direction);
    var hex = toHex(this.light.color);
    if (ui.lightColor.value !== hex) ui.lightColor.value = hex;
    ui.lightColorText.textContent = hex;
    ui.lightDiffuse.show(this.light.diffuse);
    ui.lightAmbient.show(this.light.ambient);
    ui.lightYaw.show(angles.yaw);
    ui.lightPitch.show(angles.pitch);
  };

  Viewer.prototype.refreshLightNote = function () {
    var spec = this.active && !this.active.fallback ? this.active.spec : null;
    var lit = !spec || spec.engine_uniforms.some(function (u) { return u.name === "LightColor"; });
    this.ui.lightNote.textContent = this.sceneName === null ? "Unlit: the light does not reach this view." : "Scene " + this.sceneName + "'s lights light this view.";
    this.ui.lightNote.hidden = lit;
    this.ui.lightSection.classList.toggle("matc-inactive", !lit);
  };

  Viewer.prototype.buildParamSection = function () {
    this.ui.params = h("div", { class: "matc-params", id: "matc-params" });
    this.ui.paramsEmpty = h("p", { class: "matc-note", text: "No params in this material." });
    return section("Parameters", [this.ui.params, this.ui.paramsEmpty]);
  };

  Viewer.prototype.buildNodeSection = function () {
    var self = this;
    var ui = this.ui;
    ui.nodeSelect = h("select", { id: "preview-node", "aria-label": "Preview node" });
    ui.nodeSelect.addEventListener("change", function () {
      self.chooseNode(ui.nodeSelect.value || null);
    });
    ui.nodeLine = h("button", { type: "button", class: "matc-line", hidden: true, title: "Show in the editor" });
    ui.nodeLine.addEventListener("click", function () {
      var line = Number(ui.nodeLine.getAttribute("data-line"));
      if (self.transport.reveal && line) self.transport.reveal(line);
    });
    return section("Preview node", [
      h("div", { class: "matc-row matc-row-wide" }, [ui.nodeSelect, ui.nodeLine]),
      h("p", { class: "matc-note", text: "A binding's raw value, unlit, clamped to the screen." }),
    ]);
  };

  Viewer.prototype.buildShaderSection = function () {
    var self = this;
    this.ui.showShader = h(
      "button",
      {
        type: "button",
        class: "matc-button",
        id: "show-shader",
        "aria-expanded": "false",
        onclick: function () {
          self.toggleShaderPanel();
        },
      },
      [svgIcon("M5.2 3.5 1 8l4.2 4.5.9-.9L2.8 8l3.3-3.6-.9-.9Zm5.6 0-.9.9L13.2 8l-3.3 3.6.9.9L15 8l-4.2-4.5Z"), h("span", { text: "Show shader" })]
    );
    return section("Shader", [this.ui.showShader]);
  };

  var SHADER_TABS = [
    ["glsl-fragment", "Fragment", "GLSL 4.00"],
    ["glsl-vertex", "Vertex", "GLSL 4.00"],
    ["es-fragment", "Fragment", "GLSL ES 3.00"],
    ["es-vertex", "Vertex", "GLSL ES 3.00"],
  ];

  Viewer.prototype.buildShaderPanel = function () {
    var self = this;
    var ui = this.ui;
    ui.shaderTab = "glsl-fragment";
    ui.shaderTabs = SHADER_TABS.map(function (tab) {
      return h(
        "button",
        {
          type: "button",
          role: "tab",
          class: "matc-tab",
          "data-tab": tab[0],
          "aria-selected": String(tab[0] === ui.shaderTab),
          onclick: function () {
            ui.shaderTab = tab[0];
            self.refreshShaderPanel();
          },
        },
        [h("span", { text: tab[1] }), h("small", { text: tab[2] })]
      );
    });
    ui.shaderTitle = h("div", { class: "matc-panel-title" });
    ui.shaderGutter = h("pre", { class: "matc-gutter", "aria-hidden": "true" });
    ui.shaderCode = h("pre", { class: "matc-code", id: "shader-code" });
    ui.copyShader = h("button", { type: "button", class: "matc-button", id: "copy-shader", text: "Copy" });
    ui.copyShader.addEventListener("click", function () {
      self.copyShader();
    });
    ui.saveShader = h("button", { type: "button", class: "matc-button matc-primary", id: "save-shader", text: "Save…" });
    ui.saveShader.addEventListener("click", function () {
      var shown = self.shownShader();
      if (shown) self.transport.save(shown.filename, shown.text);
    });
    var close = h("button", { type: "button", class: "matc-icon-button", id: "close-shader", title: "Close", "aria-label": "Close", text: "×" });
    close.addEventListener("click", function () {
      self.toggleShaderPanel(false);
    });
    return h("div", { class: "matc-panel", id: "shader-panel", hidden: true, role: "dialog", "aria-label": "Shader" }, [
      h("div", { class: "matc-panel-head" }, [ui.shaderTitle, close]),
      h("div", { class: "matc-tabs", role: "tablist" }, ui.shaderTabs),
      h("div", { class: "matc-code-scroll" }, [ui.shaderGutter, ui.shaderCode]),
      h("div", { class: "matc-panel-foot" }, [h("span", { class: "matc-panel-file", id: "shader-file" }), ui.copyShader, ui.saveShader]),
    ]);
  };

  Viewer.prototype.toggleShaderPanel = function (open) {
    var panel = this.ui.shaderPanel;
    var show = open === undefined ? panel.hidden : open;
    panel.hidden = !show;
    this.ui.showShader.setAttribute("aria-expanded", String(show));
    this.ui.showShader.querySelector("span").textContent = show ? "Hide shader" : "Show shader";
    if (show) this.refreshShaderPanel();
  };

  Viewer.prototype.shownShader = function () {
    var material = this.currentMaterial();
    if (!material) return null;
    var tab = this.ui.shaderTab;
    var stage = tab.indexOf("fragment") >= 0 ? "fragment" : "vertex";
    var text = tab.indexOf("es-") === 0 ? this.currentSpec()[stage] : material.glsl && material.glsl[stage];
    if (typeof text !== "string") return null; // the GLSL 4.00 twin is still on its way
    return { text: text, filename: material.name + (stage === "fragment" ? ".frag" : ".vert") };
  };

  Viewer.prototype.refreshShaderPanel = function () {
    var ui = this.ui;
    if (!ui.shaderPanel || ui.shaderPanel.hidden) return;
    ui.shaderTabs.forEach(function (tab) {
      tab.setAttribute("aria-selected", String(tab.getAttribute("data-tab") === ui.shaderTab));
    });
    var shown = this.shownShader();
    var material = this.currentMaterial();
    var es = ui.shaderTab.indexOf("es-") === 0;
    if (!es && material && !material.glsl) this.askDesktop(material);
    ui.shaderTitle.textContent = material
      ? material.name + (es && this.nodeName ? " — node " + this.nodeName : "") + (es ? " · as the viewer runs it" : " · as matc build writes it")
      : "No material";
    var text = shown ? shown.text : "";
    var lines = text.replace(/\n$/, "").split("\n");
    ui.shaderGutter.textContent = lines
      .map(function (_, i) {
        return String(i + 1);
      })
      .join("\n");
    ui.shaderCode.textContent = lines.join("\n");
    this.root.querySelector("#shader-file").textContent = shown ? shown.filename : "";
    ui.saveShader.disabled = ui.copyShader.disabled = !shown;
  };

  // A served document leaves the GLSL 4.00 twin out: ask once per document's material.
  Viewer.prototype.askDesktop = function (material) {
    if (material.glslAsked) return;
    material.glslAsked = true;
    var self = this;
    this.transport.glsl(material.name).then(
      function (glsl) {
        if (!glsl) return;
        material.glsl = glsl;
        if (self.currentMaterial() === material) self.refreshShaderPanel();
      },
      function (error) {
        self.fail(error && error.message ? error.message : String(error));
      },
    );
  };

  Viewer.prototype.copyShader = function () {
    var shown = this.shownShader();
    if (!shown) return;
    var button = this.ui.copyShader;
    function done() {
      button.textContent = "Copied";
      setTimeout(function () {
        button.textContent = "Copy";
      }, 1200);
    }
    function fallback() {
      var area = h("textarea", { class: "matc-offscreen" });
      area.value = shown.text;
      document.body.appendChild(area);
      area.select();
      try {
        document.execCommand("copy");
        done();
      } finally {
        area.remove();
      }
    }
    if (navigator.clipboard && navigator.clipboard.writeText) {
      navigator.clipboard.writeText(shown.text).then(done, fallback);
    } else {
      fallback();
    }
  };

  // ---- canvas interaction ----

  Viewer.prototype.bindCanvas = function () {
    var self = this;
    var canvas = this.canvas;
    var drag = null;
    canvas.addEventListener("pointerdown", function (event) {
      if (event.button !== 0 && event.button !== 2) return;
      drag = { id: event.pointerId, button: event.button, x: event.clientX, y: event.clientY };
      canvas.setPointerCapture(event.pointerId);
      canvas.classList.add("matc-dragging");
      event.preventDefault();
    });
    canvas.addEventListener("pointermove", function (event) {
      if (!drag || event.pointerId !== drag.id) return;
      var dx = event.clientX - drag.x;
      var dy = event.clientY - drag.y;
      drag.x = event.clientX;
      drag.y = event.clientY;
      if (!self.camera) return;
      if (drag.button === 0) {
        self.setCamera({ yaw: self.camera.yaw + dx * 0.5, pitch: self.camera.pitch + dy * 0.5 });
      } else {
        self.setCamera({ distance: self.camera.distance * Math.exp(dy * 0.01) });
      }
    });
    function end(event) {
      if (!drag || event.pointerId !== drag.id) return;
      drag = null;
      canvas.classList.remove("matc-dragging");
      if (canvas.hasPointerCapture(event.pointerId)) canvas.releasePointerCapture(event.pointerId);
    }
    canvas.addEventListener("pointerup", end);
    canvas.addEventListener("pointercancel", end);
    canvas.addEventListener("contextmenu", function (event) {
      event.preventDefault();
    });
    canvas.addEventListener(
      "wheel",
      function (event) {
        event.preventDefault();
        var scale = event.deltaMode === 1 ? 16 : event.deltaMode === 2 ? 400 : 1;
        if (!self.camera) return;
        self.setCamera({ fov: self.camera.fov + event.deltaY * scale * 0.02 });
      },
      { passive: false }
    );
    canvas.addEventListener("dblclick", function () {
      self.resetCamera();
    });
    canvas.addEventListener("keydown", function (event) {
      var c = self.camera;
      if (!c) return;
      var step = event.shiftKey ? 15 : 5;
      var keys = {
        ArrowLeft: { yaw: c.yaw - step },
        ArrowRight: { yaw: c.yaw + step },
        ArrowUp: { pitch: c.pitch - step },
        ArrowDown: { pitch: c.pitch + step },
        "+": { distance: c.distance / 1.1 },
        "-": { distance: c.distance * 1.1 },
        Home: self.scene.camera,
      };
      if (!keys[event.key]) return;
      event.preventDefault();
      self.setCamera(keys[event.key]);
    });
    this.root.addEventListener("keydown", function (event) {
      if (event.key === "Escape" && !self.ui.shaderPanel.hidden) self.toggleShaderPanel(false);
    });
  };

  // ---- choosing what to draw ----

  Viewer.prototype.chooseMaterial = function (name) {
    if (!this.good || !this.good.materials.some(function (m) { return m.name === name; })) {
      this.fail("no material " + name);
      return;
    }
    this.requestedMaterial = null; // the user's choice from now on
    this.materialName = name;
    this.nodeName = null;
    this.syncParams();
    this.request();
    this.refreshMaterialSelect();
    this.refreshParams();
    this.refreshNodes();
    this.refreshShaderPanel();
    this.refreshStatus();
  };

  Viewer.prototype.chooseNode = function (name) {
    var material = this.currentMaterial();
    if (name !== null && (!material || !material.nodes.some(function (n) { return n.name === name; }))) {
      this.fail("no node " + name);
      return;
    }
    this.nodeName = name;
    this.request();
    this.refreshNodes();
    this.refreshShaderPanel();
    this.refreshStatus();
  };

  // ---- keeping the page in step with the document ----

  Viewer.prototype.refreshMaterialSelect = function () {
    var ui = this.ui;
    var names = this.good ? this.good.materials.map(function (m) { return m.name; }) : [];
    var current = Array.prototype.map.call(ui.materialSelect.options, function (o) { return o.value; });
    if (current.join("\u0000") !== names.join("\u0000")) {
      ui.materialSelect.textContent = "";
      names.forEach(function (name) {
        ui.materialSelect.appendChild(h("option", { value: name, text: name }));
      });
    }
    if (this.materialName) ui.materialSelect.value = this.materialName;
    ui.materialRow.hidden = names.length < 2;
    var file = this.doc ? this.doc.file : "";
    this.root.querySelector("#matc-file").textContent = file;
    if (this.options.transport !== "vscode" && this.materialName) {
      document.title = this.materialName + " — " + file + " · matc view";
    }
  };

  Viewer.prototype.refreshParams = function () {
    var ui = this.ui;
    var material = this.currentMaterial();
    var params = material ? material.params : [];
    var signature = JSON.stringify([
      material && material.name,
      params.map(function (p) {
        return [p.name, p.width, p.control, p.min, p.max, p.line];
      }),
    ]);
    var self = this;
    if (signature !== ui.paramSignature) {
      ui.paramSignature = signature;
      ui.params.textContent = "";
      ui.paramControls = new Map();
      params.forEach(function (param) {
        var control = self.paramControl(param);
        ui.paramControls.set(param.name, control);
        ui.params.appendChild(control.root);
      });
    }
    params.forEach(function (param) {
      var state = self.paramState.get(self.paramKey(material.name, param.name));
      var control = ui.paramControls.get(param.name);
      control.show(state.values);
      control.mark(state.touched);
    });
    ui.paramsEmpty.hidden = params.length > 0;
    ui.paramsEmpty.textContent = material ? "No params in this material." : "No material yet.";
  };

  // One param's control: {root, show(values), mark(touched)}
  Viewer.prototype.paramControl = function (param) {
    var self = this;
    var body;
    function changed(values, from) {
      self.setParam(param.name, values, from);
    }
    var control = { root: null };
    if (param.control === "color") body = colorControl(param, control, changed);
    else body = sliderControl(param, control, changed);
    var reset = h("button", { type: "button", class: "matc-icon-button matc-reset", title: "Reset to the default", "aria-label": "Reset " + param.name, text: "↺" });
    reset.addEventListener("click", function () {
      self.resetParam(param.name);
    });
    var head = h("div", { class: "matc-param-head" }, [
      h("span", { class: "matc-param-name", text: param.name }),
      h("span", { class: "matc-type", text: param.type }),
      this.transport.reveal ? this.lineLink(param.line) : null,
      reset,
    ]);
    control.root = h("div", { class: "matc-param", "data-param": param.name, "data-control": param.control }, [head, body]);
    control.mark = function (touched) {
      control.root.classList.toggle("matc-touched", touched);
      reset.disabled = !touched;
    };
    return control;
  };

  Viewer.prototype.lineLink = function (line) {
    var self = this;
    var link = h("button", { type: "button", class: "matc-line", title: "Show in the editor", "data-line": line, text: "line " + line });
    link.addEventListener("click", function () {
      self.transport.reveal(line);
    });
    return link;
  };

  function colorControl(param, control, changed) {
    var current = param.default.slice();
    var picker = h("input", { type: "color", "aria-label": param.name });
    var hex = h("output", { class: "matc-value" });
    picker.addEventListener("input", function () {
      var rgb = fromHex(picker.value);
      current = rgb.concat(current.slice(3));
      hex.textContent = picker.value;
      changed(current, control);
    });
    var rows = [h("div", { class: "matc-row" }, [h("span", { class: "matc-label", text: "Colour" }), h("span", { class: "matc-swatch" }, [picker]), hex])];
    var alpha = null;
    if (param.width === 4) {
      alpha = rangeRow("Alpha", null, 0, 1, 0.01, current[3], format, function (v) {
        current = current.slice(0, 3).concat([v]);
        changed(current, control);
      });
      alpha.row.querySelector("input").setAttribute("aria-label", param.name + " alpha");
      alpha.row.querySelector("input").removeAttribute("id");
      rows.push(alpha.row);
    }
    control.show = function (values) {
      current = values.slice();
      var text = toHex(values);
      if (picker.value !== text) picker.value = text;
      hex.textContent = text;
      if (alpha) alpha.show(values[3]);
    };
    return h("div", { class: "matc-param-body" }, rows);
  }

  function sliderControl(param, control, changed) {
    var current = param.default.slice();
    var labels = param.width === 1 ? ["Value"] : ["x", "y", "z", "w"].slice(0, param.width);
    var parts = labels.map(function (label, i) {
      var range = h("input", { type: "range", min: param.min, max: param.max, step: "any", "aria-label": param.name + (param.width > 1 ? "." + label : "") });
      var number = h("input", { type: "number", class: "matc-number", step: "any", "aria-label": param.name + (param.width > 1 ? "." + label : "") + " value" });
      function set(v, from) {
        if (!isFinite(v)) return;
        current = current.slice();
        current[i] = v;
        if (from !== range) range.value = String(v);
        if (from !== number) number.value = format(v);
        changed(current, control);
      }
      range.addEventListener("input", function () {
        set(parseFloat(range.value), range);
      });
      number.addEventListener("input", function () {
        set(parseFloat(number.value), number);
      });
      return {
        row: h("label", { class: "matc-row" }, [h("span", { class: "matc-label", text: label }), range, number]),
        show: function (v) {
          range.value = String(v);
          if (document.activeElement !== number) number.value = format(v);
        },
      };
    });
    control.show = function (values) {
      current = values.slice();
      parts.forEach(function (part, i) {
        part.show(values[i]);
      });
    };
    return h("div", { class: "matc-param-body" }, parts.map(function (p) { return p.row; }));
  }

  Viewer.prototype.refreshNodes = function () {
    var ui = this.ui;
    var material = this.currentMaterial();
    var nodes = material ? material.nodes : [];
    var signature = JSON.stringify(nodes.map(function (n) { return [n.name, n.type]; }));
    if (signature !== ui.nodeSignature) {
      ui.nodeSignature = signature;
      ui.nodeSelect.textContent = "";
      ui.nodeSelect.appendChild(h("option", { value: "", text: "Lit output" }));
      nodes.forEach(function (node) {
        ui.nodeSelect.appendChild(h("option", { value: node.name, text: (node.label || node.name) + " : " + node.type }));
      });
    }
    ui.nodeSelect.value = this.nodeName || "";
    ui.nodeSelect.disabled = !material;
    var name = this.nodeName;
    var node = nodes.filter(function (n) { return n.name === name; })[0];
    ui.nodeLine.hidden = !(node && this.transport.reveal);
    if (node) {
      ui.nodeLine.setAttribute("data-line", node.line);
      ui.nodeLine.textContent = "line " + node.line;
    }
  };

  Viewer.prototype.refreshDiagnostics = function () {
    var ui = this.ui;
    var doc = this.doc;
    var diagnostics = doc ? doc.diagnostics : [];
    var failed = doc && !doc.ok;
    var empty = doc && doc.ok && doc.materials.length === 0;
    ui.overlay.textContent = "";
    if (failed || this.driverLog || empty) {
      ui.overlay.appendChild(this.overlayHead(failed, empty));
      var list = h("div", { class: "matc-diagnostics" });
      // Errors first: they are why nothing new draws; the warnings follow, in file order.
      var ordered = diagnostics.filter(function (d) { return d.severity === "error"; }).concat(
        diagnostics.filter(function (d) { return d.severity !== "error"; }));
      if (failed) ordered.forEach(function (d) { list.appendChild(diagnosticBlock(d)); });
      if (this.driverLog) list.appendChild(h("pre", { class: "matc-diagnostic matc-error", text: this.driverLog }));
      ui.overlay.appendChild(list);
      ui.overlay.hidden = false;
    } else {
      ui.overlay.hidden = true;
    }
    var warnings = failed ? [] : diagnostics.filter(function (d) { return d.severity !== "error"; });
    ui.warnings.hidden = warnings.length === 0;
    ui.warnings.textContent = "⚠ " + plural(warnings.length, "warning");
    ui.warningList.textContent = "";
    warnings.forEach(function (d) { ui.warningList.appendChild(diagnosticBlock(d)); });
    if (!warnings.length) {
      ui.warningList.hidden = true;
      ui.warnings.setAttribute("aria-expanded", "false");
    }
  };

  Viewer.prototype.overlayHead = function (failed, empty) {
    var doc = this.doc;
    var errors = doc.diagnostics.filter(function (d) { return d.severity === "error"; }).length;
    var title, detail;
    if (failed) {
      title = plural(errors, "error") + " in " + doc.file;
      detail = this.active ? "still drawing the last good shader" : "nothing has compiled yet: drawing a checker";
    } else if (this.driverLog) {
      title = "WebGL rejected the shader";
      detail = "drawing a checker instead";
    } else if (empty) {
      title = "No material in " + doc.file;
      detail = "";
    }
    var toggle = h("button", { type: "button", class: "matc-icon-button", title: "Fold", "aria-label": "Fold", text: "▾" });
    var overlay = this.ui.overlay;
    toggle.addEventListener("click", function () {
      overlay.classList.toggle("matc-folded");
      toggle.textContent = overlay.classList.contains("matc-folded") ? "▸" : "▾";
    });
    return h("div", { class: "matc-overlay-head" }, [
      h("span", { class: "matc-overlay-title", text: title }),
      detail ? h("span", { class: "matc-overlay-detail", text: detail }) : null,
      toggle,
    ]);
  };

  function diagnosticBlock(d) {
    var severity = d.severity === "error" ? "matc-error" : d.severity === "warning" ? "matc-warn" : "matc-info";
    return h("pre", { class: "matc-diagnostic " + severity, "data-line": d.line, "data-column": d.column, text: d.text || d.message });
  }

  Viewer.prototype.refreshStatus = function () {
    var parts = [];
    var drawn = this.drawnMesh();
    var data = this.meshData.get(drawn);
    if (this.materialName) parts.push(this.materialName + (this.nodeName ? " › " + this.nodeName : ""));
    if (this.doc) parts.push(this.doc.file);
    var scene = this.writtenScene();
    var label = drawn === this.meshName ? drawn : scene.mesh_file; // a scene's file: its base name
    parts.push(label + (this.meshLoading.has(drawn) ? " (loading)" : ""));
    if (data) parts.push(data.triangles.toLocaleString("en") + " triangles");
    this.statusText = parts.join("  ·  ");
    this.refreshTiming(true);
  };

  Viewer.prototype.refreshTiming = function (force) {
    var now = performance.now();
    if (!force && now - (this.timingShown || 0) < 250) return;
    this.timingShown = now;
    // while frames follow each other (a drag), the interval between them; else the draw call's own time
    var continuous = this.frameMs !== null && now - this.lastFrameAt < 500;
    var timing = !this.hooks.frames ? "" : continuous ? this.frameMs.toFixed(1) + " ms/frame" : "draw " + this.drawMs.toFixed(1) + " ms";
    this.ui.status.textContent = this.statusText + (timing ? "  ·  " + timing : "");
  };

  Viewer.prototype.showUnavailable = function () {
    this.ui.loading.hidden = true;
    this.ui.stage.appendChild(
      h("div", { class: "matc-unavailable", role: "alert" }, [
        h("strong", { text: "WebGL2 is not available" }),
        h("p", { text: "This viewer draws with WebGL2, which this browser or its settings do not provide (hardware acceleration off, or an old browser)." }),
      ])
    );
    this.lastError = "WebGL2 is not available";
    this.record("error");
  };

  // ---- start ----

  function start(root, boot) {
    var host = root || document.getElementById("matc-viewer");
    if (!host) {
      host = h("div", { id: "matc-viewer" });
      document.body.appendChild(host);
    }
    var viewer = new Viewer(host, boot || {});
    viewer.start();
    return viewer;
  }

  function readBoot() {
    var node = document.getElementById("matc-boot");
    var text = node ? node.textContent.trim() : "";
    if (!text || text.indexOf("{{") === 0) return {};
    return JSON.parse(text);
  }

  window.MatcViewer = { start: start, readBoot: readBoot };

  function boot() {
    start(document.getElementById("matc-viewer"), readBoot());
  }

  if (document.readyState === "loading") document.addEventListener("DOMContentLoaded", boot);
  else boot();
})();
