// A design page: 3D view of cadfile.stl (parsed here) and the point cloud, metrics, trims, tree, files, neighbours.
"use strict";
(function () {
  const el = AV.el;
  const name = decodeURIComponent(location.pathname.split("/")[2] || "");
  const listQuery = location.search.slice(1); // the list view this design was opened from
  const api = "/api/designs/" + encodeURIComponent(name);
  const KIND_COLOURS = {
    hub: "#4d4d4d", tube: "#8c8c8c", side_flange: "#a6a6a6", axial_flange: "#a6a6a6", motor: "#d62728",
    propeller: "#1f77b4", wing: "#2ca02c", servo: "#e377c2", fuselage: "#9467bd", battery: "#ff7f0e",
    sensor: "#8c564b", cargo_case: "#17becf", cargo: "#bcbd22", battery_controller: "#7f7f7f",
  };
  const view = { triangles: null, runs: null, points: null, div: document.getElementById("view3d") };
  let fileState = {};

  function mark(key, value) { document.body.dataset[key] = String(value); }

  // the page's own view (camera preset, trims column, point cloud on) lives in the URL's fragment, so a link
  // shows the same view; the query stays the list's (it goes to the neighbours API as it is)
  const viewState = new URLSearchParams(location.hash.slice(1));
  function keepView(key, value) {
    if (value === null || value === undefined || value === "") viewState.delete(key); else viewState.set(key, value);
    history.replaceState(null, "", location.pathname + location.search + (viewState.toString() ? "#" + viewState : ""));
    for (const which of ["prev", "next"]) {  // stepping through the list keeps the view
      const a = document.getElementById(which);
      if (a.href) a.href = a.href.split("#")[0] + location.hash;
    }
  }

  function navigation(nb) {
    const pos = document.getElementById("position");
    pos.textContent = nb.position === null ? "not in the current list" : (nb.position + 1) + " of " + nb.total;
    for (const which of ["prev", "next"]) {
      const a = document.getElementById(which);
      if (nb[which]) {
        a.href = AV.designURL(nb[which], listQuery) + location.hash;
        a.classList.remove("muted"); a.title = nb[which];
      }
      else a.removeAttribute("href");
    }
  }

  // ← / → open the previous / next design of the list (not while typing in a field)
  document.addEventListener("keydown", (ev) => {
    if (ev.altKey || ev.ctrlKey || ev.metaKey || ev.shiftKey) return;
    if (ev.target && /^(INPUT|SELECT|TEXTAREA)$/.test(ev.target.tagName)) return;
    const link = document.getElementById(ev.key === "ArrowLeft" ? "prev" : ev.key === "ArrowRight" ? "next" : "");
    if (link && link.href) { ev.preventDefault(); location.href = link.href; }
  });

  function facts(row) {
    const box = document.getElementById("facts");
    const items = [["status", row.status], ["hub type", row.hub_type], ["propellers", row.n_propellers],
      ["wings", row.n_wings], ["batteries", row.n_batteries], ["split", row.split], ["folder", row.folder]];
    for (const [label, value] of items) box.append(el("span", {}, [el("span", { class: "muted", text: label + ": " }), AV.fmt(value)]));
  }

  function missingText(entry) {
    return entry.status === "damaged" ? "missing (damaged: " + entry.reason + ")" : "missing";
  }

  function metrics(detail) {
    const box = document.getElementById("metrics");
    if (!detail.output) {
      box.append(el("span", { class: "missing", text: "output.json: " + missingText(fileState["output.json"]) }));
      return;
    }
    const table = el("table", { class: "kv" });
    for (const m of detail.output) {
      table.append(el("tr", {}, [el("td", { text: m.key }), el("td", { class: "num", text: AV.fmt(m.value) }),
        el("td", { class: "muted", text: m.unit === "-" ? "" : m.unit })]));
    }
    box.append(table);
  }

  function files(detail) {
    const list = document.getElementById("files");
    for (const f of detail.files) {
      if (f.status === "ok") {
        list.append(el("li", {}, [el("a", { href: AV.fileURL(name, f.name), download: f.name, text: f.name }),
          " ", el("span", { class: "muted", text: AV.humanSize(f.size) })]));
      } else {
        list.append(el("li", { "data-missing": f.name }, [f.name + " ", el("span", { class: "missing", text: missingText(f) })]));
      }
    }
  }

  function outline(key, value, depth) {
    if (value !== null && typeof value === "object") {
      const entries = Array.isArray(value) ? value.map((v, i) => [String(i), v]) : Object.entries(value);
      const kind = !Array.isArray(value) && typeof value.node_type === "string" ? value.node_type : "";
      const summary = el("summary", {}, [el("span", { class: "key", text: key }),
        kind ? " " + kind : "", Array.isArray(value) ? " [" + value.length + "]" : ""]);
      const node = el("details", { open: depth < 2 }, [summary]);
      for (const [k, v] of entries) if (k !== "node_type") node.append(outline(k, v, depth + 1));
      return node;
    }
    return el("div", { class: "leaf" }, [el("span", { class: "key", text: key }), ": ", AV.fmt(value)]);
  }

  function tree(detail) {
    const box = document.getElementById("tree");
    if (detail.tree === null) {
      box.append(el("span", { class: "missing", text: "design_tree.json: " + missingText(fileState["design_tree.json"]) }));
      return;
    }
    box.append(outline("design", detail.tree, 0));
    document.getElementById("expand").addEventListener("click", () => box.querySelectorAll("details").forEach((d) => { d.open = true; }));
    document.getElementById("collapse").addEventListener("click", () => box.querySelectorAll("details").forEach((d) => { d.open = false; }));
  }

  function trims(detail) {
    const note = document.getElementById("trims-note");
    const select = document.getElementById("trim-column");
    if (!detail.trims) {
      note.append(el("span", { class: "missing", text: "trims.npy: " + missingText(fileState["trims.npy"]) }));
      document.getElementById("trims").replaceWith(el("div", { id: "trims", class: "empty-note",
        text: "No trims to plot: this design folder has no readable trims.npy." }));
      select.disabled = true;
      mark("trims", 0);
      return;
    }
    const t = detail.trims;
    t.columns.forEach((c, i) => select.append(el("option", { value: i, text: c.name + (c.unit === "-" ? "" : " [" + c.unit + "]") })));
    const wanted = t.columns.findIndex((c) => c.name === viewState.get("trims"));
    const start = wanted >= 0 ? wanted : t.columns.findIndex((c) => c.name === "distance");
    select.value = String(Math.max(0, start));
    const trimmed = t.trimmed.filter(Boolean).length;
    note.textContent = trimmed ? trimmed + " of " + t.trimmed.length + " speeds trimmed"
      : "no speed trimmed: every row of trims.npy is zero";
    if (!trimmed) {  // nothing to draw: say so instead of an empty plot with a meaningless axis
      const plot = document.getElementById("trims");
      plot.replaceWith(el("div", { id: "trims", class: "empty-note",
        text: "This design trims at no speed from 0 to " + t.speed_m_s[t.speed_m_s.length - 1] +
          " m/s, so there is no curve to show." }));
      select.disabled = true;
      mark("trims", 0);
      return;
    }
    const draw = async () => {
      const Plotly = await AV.plotly;
      const c = t.columns[+select.value];
      const unit = c.unit === "-" ? "" : " [" + c.unit + "]";
      Plotly.react("trims", [{ x: t.speed_m_s, y: c.values, type: "scatter", mode: "lines+markers", name: c.name,
        connectgaps: false, marker: { size: 5 } }],
      { margin: { l: 60, r: 10, t: 10, b: 45 }, xaxis: { title: { text: "speed [m/s]" } }, yaxis: { title: { text: c.name + unit } } },
      AV.plotConfig).then(() => mark("trims", c.values.filter((v) => v !== null).length));
    };
    select.addEventListener("change", () => { keepView("trims", t.columns[+select.value].name); draw(); });
    draw();
  }

  // triangles (Float32Array, 9 per triangle, CAD frame mm, z down) → a mesh3d trace in a z-up frame
  function meshTrace(ranges, label, colour) {
    const tri = view.triangles;
    let n = 0;
    for (const [, count] of ranges) n += count;
    const x = new Float32Array(3 * n), y = new Float32Array(3 * n), z = new Float32Array(3 * n);
    const i = new Int32Array(n), j = new Int32Array(n), k = new Int32Array(n);
    let t = 0;
    for (const [start, count] of ranges) {
      for (let s = start; s < start + count; s++, t++) {
        for (let v = 0; v < 3; v++) {
          const src = 9 * s + 3 * v;
          x[3 * t + v] = tri[src]; y[3 * t + v] = -tri[src + 1]; z[3 * t + v] = -tri[src + 2];
        }
        i[t] = 3 * t; j[t] = 3 * t + 1; k[t] = 3 * t + 2;
      }
    }
    return { type: "mesh3d", x, y, z, i, j, k, name: label, color: colour, flatshading: true, showlegend: true,
      hoverinfo: "name", lighting: { ambient: 0.55, diffuse: 0.8, specular: 0.1 }, showscale: false };
  }

  function meshTraces() {
    if (!view.triangles) return [];
    const n = view.triangles.length / 9;
    if (!view.runs) return [meshTrace([[0, n]], "cadfile.stl", "#6a8caf")];
    const byKind = new Map();
    let start = 0;
    for (const run of view.runs) {
      if (!byKind.has(run.kind)) byKind.set(run.kind, []);
      byKind.get(run.kind).push([start, run.triangles]);
      start += run.triangles;
    }
    return [...byKind.entries()].map(([kind, ranges]) => meshTrace(ranges, kind, KIND_COLOURS[kind] || "#6a8caf"));
  }

  function pointsTrace() {
    const { x, y, z } = AV.upFrame(view.points);
    return { type: "scatter3d", mode: "markers", x, y, z, name: "point cloud", hoverinfo: "name",
      marker: { size: 1.6, color: "#c0392b" } };
  }

  const layout = {
    margin: { l: 0, r: 0, t: 0, b: 0 }, uirevision: "design", showlegend: true, legend: { x: 0, y: 1 },
    scene: { aspectmode: "data", bgcolor: "#ffffff", camera: { eye: { x: 1.3, y: -1.3, z: 0.9 } },
      xaxis: { visible: false }, yaxis: { visible: false }, zaxis: { visible: false } },
  };

  // camera presets in the z-up frame of the traces; "fit" frames the whole aircraft (tall designs too)
  const CAMERAS = {
    iso: { eye: { x: 1.3, y: -1.3, z: 0.9 }, up: { x: 0, y: 0, z: 1 } },
    top: { eye: { x: 0, y: 0, z: 2.2 }, up: { x: 1, y: 0, z: 0 } },
    front: { eye: { x: 2.2, y: 0, z: 0 }, up: { x: 0, y: 0, z: 1 } },
    side: { eye: { x: 0, y: -2.2, z: 0 }, up: { x: 0, y: 0, z: 1 } },
  };
  CAMERAS.fit = { eye: { x: 1.6, y: -1.6, z: 1.1 }, up: { x: 0, y: 0, z: 1 }, center: { x: 0, y: 0, z: 0 } };
  layout.scene.camera = JSON.parse(JSON.stringify(CAMERAS.fit));  // far enough that tall designs are not clipped

  async function setView(which) {
    const Plotly = await AV.plotly;
    const camera = JSON.parse(JSON.stringify(CAMERAS[which] || CAMERAS.iso));
    layout.scene.camera = camera;
    if (view.div.data) await Plotly.relayout(view.div, { "scene.camera": camera, "scene.aspectmode": "data" });
    keepView("view", which === "fit" ? null : which);
    mark("camera", which);
  }

  async function draw() {
    const Plotly = await AV.plotly;
    const traces = [];
    if (document.getElementById("show-mesh").checked) traces.push(...meshTraces());
    if (document.getElementById("show-points").checked && view.points) traces.push(pointsTrace());
    const empty = document.getElementById("view-empty");
    if (!traces.length) {  // no gridlines of an empty scene: say what is missing
      view.div.hidden = true;
      document.getElementById("views").hidden = true;
      if (!empty) {
        const none = !view.triangles && !view.points;
        view.div.after(el("div", { id: "view-empty", class: "empty-note", text: none
          ? "Nothing to show in 3D: this design folder has neither a readable cadfile.stl nor a pointCloud.npy."
          : "Both layers are switched off: tick mesh or point cloud above." }));
      }
      mark("view", "empty");
      return;
    }
    if (empty) empty.remove();
    view.div.hidden = false;
    document.getElementById("views").hidden = false;
    await Plotly.react(view.div, traces, layout, AV.plotConfig);
    mark("view", "ready");
  }

  async function loadPoints() {
    if (view.points) return;
    const entry = fileState["pointCloud.npy"];
    if (!entry || entry.status !== "ok") throw new Error("pointCloud.npy: " + missingText(entry || { status: "missing" }));
    const response = await fetch(AV.fileURL(name, "pointCloud.npy"));
    if (!response.ok) throw new Error("pointCloud.npy: missing");
    const arr = AVFormats.parseNPY(await response.arrayBuffer());
    if (arr.shape.length !== 2 || arr.shape[1] !== 3) throw new Error("pointCloud.npy: not an (n, 3) array");
    view.points = arr;
  }

  async function view3d() {
    const note = document.getElementById("view-note");
    for (const button of document.querySelectorAll("#views button")) {
      button.addEventListener("click", () => setView(button.dataset.view));
    }
    const showPoints = document.getElementById("show-points");
    document.getElementById("show-mesh").addEventListener("change", draw);
    showPoints.addEventListener("change", async () => {
      try { if (showPoints.checked) await loadPoints(); } catch (err) { note.textContent = err.message; showPoints.checked = false; }
      keepView("points", showPoints.checked ? "1" : null);
      draw();
    });
    if (CAMERAS[viewState.get("view")]) layout.scene.camera = JSON.parse(JSON.stringify(CAMERAS[viewState.get("view")]));
    if (viewState.get("points") === "1") {
      try { await loadPoints(); showPoints.checked = true; } catch (err) { /* said below, where the view is drawn */ }
    }
    const stl = fileState["cadfile.stl"];
    // the part split (server side, re-placed parts) is asked for together with the STL, so that one draw
    // usually suffices; a slow answer only recolours a view that is already there
    const partsAnswer = stl && stl.status === "ok" ? AV.getJSON(api + "/parts").catch(() => null) : Promise.resolve(null);
    let split = null;
    const useSplit = (answer) => {
      split = answer;
      if (answer && answer.known) view.runs = answer.runs;
    };
    try {
      if (!stl || stl.status !== "ok") throw new Error("cadfile.stl: " + missingText(stl || { status: "missing" }));
      const response = await fetch(AV.fileURL(name, "cadfile.stl"));
      if (!response.ok) throw new Error("cadfile.stl: missing");
      view.triangles = AVFormats.parseSTL(await response.arrayBuffer());
      useSplit(await Promise.race([partsAnswer, new Promise((resolve) => setTimeout(() => resolve(undefined), 1500))]));
    } catch (err) {
      note.append(el("span", { class: "missing", text: err.message }));
      try { await loadPoints(); showPoints.checked = true; } catch (e) { /* neither: an empty view */ }
    }
    await draw();
    if (!view.triangles) { mark("parts", "unknown"); return; }
    if (split === undefined) {  // not back yet: recolour when it is
      useSplit(await partsAnswer);
      if (view.runs) await draw();
    }
    const count = (view.triangles.length / 9).toLocaleString("en") + " triangles";
    note.textContent = view.runs ? count + ", coloured by part kind"
      : count + (split && split.reason ? " (one colour: " + split.reason + ")" : "");
    mark("parts", view.runs ? "known" : "unknown");
  }

  async function predictions() {
    let result;
    try { result = await AV.getJSON(api + "/predictions"); } catch (err) { return; }
    const card = document.getElementById("predictions-card");
    const box = document.getElementById("predictions");
    card.hidden = false;
    if (!result.available) { box.append(el("span", { class: "muted", text: result.reason })); return; }
    const table = el("table", { class: "kv" }, [el("tr", {}, [el("th", { text: "" }), el("th", { text: "predicted" }),
      el("th", { text: "evaluated" }), el("th", { text: "" })])]);
    for (const p of result.values) {
      table.append(el("tr", {}, [el("td", { text: p.label }), el("td", { class: "num", text: AV.fmt(p.predicted) }),
        el("td", { class: "num", text: AV.fmt(p.evaluated) }), el("td", { class: "muted", text: p.unit === "-" ? "" : p.unit })]));
    }
    box.append(table);
  }

  async function main() {
    document.getElementById("name").textContent = name;
    document.title = name + " \u00b7 AircraftVerse viewer";
    document.getElementById("back").href = "/" + (listQuery ? "?" + listQuery : "");
    AV.getJSON(api + "/neighbours" + (listQuery ? "?" + listQuery : "")).then(navigation).catch(() => {
      document.getElementById("position").textContent = "";
    });
    let detail;
    try { detail = await AV.getJSON(api); } catch (err) { AV.showError(err); mark("view", "error"); return; }
    fileState = Object.fromEntries(detail.files.map((f) => [f.name, f]));
    facts(detail.row);
    metrics(detail);
    files(detail);
    tree(detail);
    trims(detail);
    predictions();
    try { await view3d(); } catch (err) { AV.showError(err); mark("view", "error"); }
  }

  main();
})();
