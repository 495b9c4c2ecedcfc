// AircraftVerse viewer: helpers shared by the three pages. Every value from the server is put into the page as
// text (textContent / attributes), never parsed as HTML, so a design name or file content cannot inject markup.
"use strict";
window.AV = (function () {
  function el(tag, attrs, children) {
    const node = document.createElement(tag);
    for (const [key, value] of Object.entries(attrs || {})) {
      if (value === null || value === undefined || value === false) continue;
      if (key === "text") node.textContent = String(value);
      else if (key === "class") node.className = value;
      else if (key.startsWith("on")) node.addEventListener(key.slice(2), value);
      else node.setAttribute(key, value === true ? "" : String(value));
    }
    for (const child of [].concat(children || [])) {
      if (child === null || child === undefined) continue;
      node.append(child instanceof Node ? child : document.createTextNode(String(child)));
    }
    return node;
  }

  async function getJSON(url) {
    const response = await fetch(url, { headers: { Accept: "application/json" } });
    let body = null;
    try { body = await response.json(); } catch (err) { body = null; }
    if (!response.ok) {
      const detail = body && body.detail ? body.detail : response.status + " " + response.statusText;
      throw new Error(String(detail));
    }
    return body;
  }

  function showError(err) {
    const box = document.getElementById("error");
    if (box) box.textContent = String(err && err.message ? err.message : err);
  }

  function clearError() {
    const box = document.getElementById("error");
    if (box) box.textContent = "";
  }

  function fmt(value, key) {
    if (value === null || value === undefined) return "\u2013";
    if (typeof value !== "number") return String(value);
    if (Number.isInteger(value)) return String(value);
    const a = Math.abs(value);
    if (a !== 0 && (a < 1e-3 || a >= 1e9)) return value.toExponential(3);
    if (a >= 1000) return String(Math.round(value));
    return value.toPrecision(4).replace(/(\.\d*?)0+$/, "$1").replace(/\.$/, "");
  }

  function designURL(name, listQuery) {
    const q = listQuery ? String(listQuery) : "";
    return "/design/" + encodeURIComponent(name) + (q ? "?" + q : "");
  }

  function fileURL(name, file) {
    return "/files/" + encodeURIComponent(name) + "/" + encodeURIComponent(file);
  }

  function humanSize(bytes) {
    if (bytes === null || bytes === undefined) return "";
    if (bytes < 1024) return bytes + " B";
    if (bytes < 1024 * 1024) return (bytes / 1024).toFixed(1) + " KiB";
    return (bytes / 1024 / 1024).toFixed(1) + " MiB";
  }

  const plotConfig = { displaylogo: false, responsive: true, displayModeBar: "hover" };

  // plotly.js (4.8 MB) loads asynchronously (<script id="plotly-js" async>): the page fetches its data meanwhile
  const plotly = new Promise((resolve, reject) => {
    if (window.Plotly) { resolve(window.Plotly); return; }
    const script = document.getElementById("plotly-js");
    if (!script) { reject(new Error("this page does not load plotly.js")); return; }
    script.addEventListener("load", () => resolve(window.Plotly));
    script.addEventListener("error", () => reject(new Error("plotly.min.js could not be loaded from this server")));
  });
  plotly.catch(() => {});  // pages without plots never wait for it: no "uncaught" error; those that do see it

  function axisLabel(c) { return c.label + (c.unit && c.unit !== "-" ? " [" + c.unit + "]" : ""); }

  // an (n, 3) pointCloud.npy (CAD frame mm, z down) as x, y, z arrays in the views' z-up frame
  function upFrame(points) {
    const n = points.shape[0];
    const x = new Float32Array(n), y = new Float32Array(n), z = new Float32Array(n);
    for (let r = 0; r < n; r++) { x[r] = points.data[3 * r]; y[r] = -points.data[3 * r + 1]; z[r] = -points.data[3 * r + 2]; }
    return { x, y, z };
  }

  function compareURL(names, listQuery) {
    const q = new URLSearchParams(listQuery || "");
    q.set("designs", names.join(","));
    return "/compare?" + q.toString();
  }

  return { el, getJSON, showError, clearError, fmt, designURL, fileURL, compareURL, humanSize, plotConfig, plotly,
    axisLabel, upFrame };
})();
