// Parsers for the design files the browser reads itself: STL (binary or ASCII) and .npy (little-endian numbers).
"use strict";
window.AVFormats = (function () {
  // Triangles of an STL file as a Float32Array of 9 numbers per triangle (three vertices, mm).
  function parseSTL(buffer) {
    const view = new DataView(buffer);
    if (buffer.byteLength >= 84) {
      const n = view.getUint32(80, true);
      if (84 + 50 * n === buffer.byteLength) {
        const out = new Float32Array(9 * n);
        for (let t = 0; t < n; t++) {
          const base = 84 + 50 * t + 12;
          for (let q = 0; q < 9; q++) out[9 * t + q] = view.getFloat32(base + 4 * q, true);
        }
        return out;
      }
    }
    const text = new TextDecoder("ascii").decode(new Uint8Array(buffer));
    if (!/^\s*solid/.test(text)) throw new Error("cadfile.stl is neither a binary nor an ASCII STL");
    const numbers = [];
    const re = /vertex\s+(\S+)\s+(\S+)\s+(\S+)/g;
    let m;
    while ((m = re.exec(text)) !== null) numbers.push(+m[1], +m[2], +m[3]);
    if (!numbers.length || numbers.length % 9 !== 0 || numbers.some((v) => !Number.isFinite(v))) {
      throw new Error("cadfile.stl: the ASCII STL has no complete triangles");
    }
    return Float32Array.from(numbers);
  }

  const NPY_TYPES = { "<f4": [Float32Array, 4], "<f8": [Float64Array, 8], "<i4": [Int32Array, 4], "<i8": [BigInt64Array, 8] };

  // An .npy array: {shape, data} (C order); only little-endian numeric arrays, never pickles.
  function parseNPY(buffer) {
    const bytes = new Uint8Array(buffer);
    const magic = String.fromCharCode.apply(null, bytes.slice(1, 6));
    if (bytes[0] !== 0x93 || magic !== "NUMPY") throw new Error("not a .npy file");
    const view = new DataView(buffer);
    const major = bytes[6];
    const headerLength = major === 1 ? view.getUint16(8, true) : view.getUint32(8, true);
    const start = major === 1 ? 10 : 12;
    const header = new TextDecoder("latin1").decode(bytes.slice(start, start + headerLength));
    const descr = (/'descr':\s*'([^']+)'/.exec(header) || [])[1];
    const fortran = /'fortran_order':\s*True/.test(header);
    const shape = ((/'shape':\s*\(([^)]*)\)/.exec(header) || [])[1] || "").split(",").filter((s) => s.trim()).map(Number);
    const type = NPY_TYPES[descr];
    if (!type || fortran) throw new Error("unsupported .npy array (" + descr + ")");
    const count = shape.reduce((a, b) => a * b, 1);
    const offset = start + headerLength;
    if (offset + count * type[1] > buffer.byteLength) throw new Error("truncated .npy file");
    const raw = new type[0](buffer.slice(offset, offset + count * type[1]));
    const data = raw instanceof BigInt64Array ? Float64Array.from(raw, Number) : raw;
    return { shape, data };
  }

  return { parseSTL, parseNPY };
})();
