// The compare page: 2-4 designs side by side — metrics with differences, trims overlaid, point-cloud 3D views.
"use strict";
(function () {
  const el = AV.el;
  const page = new URLSearchParams(location.search);
  const names = (page.get("designs") || "").split(",").filter(Boolean);
  page.delete("designs");
  const listQuery = page.toString();  // the list view the comparison was opened from
  const COLOURS = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd"];

  function mark(key, value) { document.body.dataset[key] = String(value); }

  function difference(value, base) {
    if (typeof value !== "number" || typeof base !== "number") return "";
    const d = value - base;
    if (d === 0) return "=";
    const rel = base !== 0 ? " (" + (d > 0 ? "+" : "") + (100 * d / Math.abs(base)).toFixed(1) + " %)" : "";
    return (d > 0 ? "+" : "") + AV.fmt(d) + rel;
  }

  function metrics(details) {
    const table = document.getElementById("metrics");
    table.append(el("tr", {}, [el("th", { text: "" }), ...details.map((d, i) => el("th", {},
      el("a", { href: AV.designURL(d.row.name, listQuery), text: d.row.name, style: "color:" + COLOURS[i] })))]));
    const facts = [["status", (d) => d.row.status], ["hub type", (d) => d.row.hub_type],
      ["propellers", (d) => d.row.n_propellers], ["wings", (d) => d.row.n_wings], ["batteries", (d) => d.row.n_batteries]];
    for (const [label, get] of facts) {
      table.append(el("tr", {}, [el("td", { text: label }), ...details.map((d) => el("td", { text: AV.fmt(get(d)) }))]));
    }
    const keys = [];
    for (const d of details) for (const m of d.output || []) if (!keys.some((k) => k.key === m.key)) keys.push(m);
    for (const k of keys) {
      const values = details.map((d) => { const m = (d.output || []).find((x) => x.key === k.key); return m ? m.value : null; });
      const cells = values.map((v, i) => el("td", { class: "num", "data-key": k.key }, [AV.fmt(v),
        i > 0 && difference(v, values[0]) ? el("div", { class: "diff", text: difference(v, values[0]) }) : null]));
      table.append(el("tr", {}, [el("td", { text: k.key + (k.unit && k.unit !== "-" ? " [" + k.unit + "]" : "") }), ...cells]));
    }
  }

  async function trims(details) {
    const select = document.getElementById("trim-column");
    const note = document.getElementById("trims-note");
    const withTrims = details.filter((d) => d.trims && d.trims.trimmed.some(Boolean));
    const without = details.filter((d) => !withTrims.includes(d)).map((d) => d.row.name);
    if (without.length) note.textContent = "no trimmed speed (or no trims.npy): " + without.join(", ");
    if (!withTrims.length) {
      document.getElementById("trims").replaceWith(el("div", { id: "trims", class: "empty-note",
        text: "None of these designs trims at any speed: there are no curves to overlay." }));
      select.disabled = true;
      mark("trims", 0);
      return;
    }
    const columns = withTrims[0].trims.columns;
    columns.forEach((c, i) => select.append(el("option", { value: i, text: AV.axisLabel({ label: c.name, unit: c.unit }) })));
    select.value = String(Math.max(0, columns.findIndex((c) => c.name === "distance")));
    const draw = async () => {
      const Plotly = await AV.plotly;
      const c = columns[+select.value];
      const traces = withTrims.map((d) => {
        const col = d.trims.columns.find((x) => x.name === c.name);
        return { x: d.trims.speed_m_s, y: col ? col.values : [], type: "scatter", mode: "lines+markers", name: d.row.name,
          connectgaps: false, marker: { size: 4 }, line: { color: COLOURS[details.indexOf(d)] } };
      });
      await Plotly.react("trims", traces, { margin: { l: 60, r: 10, t: 10, b: 45 }, legend: { orientation: "h" },
        xaxis: { title: { text: "speed [m/s]" } }, yaxis: { title: { text: AV.axisLabel({ label: c.name, unit: c.unit }) } } },
      AV.plotConfig);
      mark("trims", traces.length);
    };
    select.addEventListener("change", draw);
    await draw();
  }

  async function views(details) {
    const box = document.getElementById("views");
    const Plotly = await AV.plotly;
    let drawn = 0;
    await Promise.all(details.map(async (d, i) => {
      const card = el("div", { class: "plot-card" }, [el("h3", { text: d.row.name, style: "color:" + COLOURS[i] })]);
      box.append(card);
      const entry = d.files.find((f) => f.name === "pointCloud.npy");
      if (!entry || entry.status !== "ok") {
        card.append(el("div", { class: "empty-note", text: "no readable pointCloud.npy for this design" }));
        return;
      }
      try {
        const response = await fetch(AV.fileURL(d.row.name, "pointCloud.npy"));
        if (!response.ok) throw new Error("pointCloud.npy: " + response.status);
        const p = AVFormats.parseNPY(await response.arrayBuffer());
        const { x, y, z } = AV.upFrame(p);
        const div = el("div", { class: "plot" });
        card.append(div);
        await Plotly.newPlot(div, [{ type: "scatter3d", mode: "markers", x, y, z, hoverinfo: "skip",
          marker: { size: 1.4, color: COLOURS[i] } }], { margin: { l: 0, r: 0, t: 0, b: 0 },
          scene: { aspectmode: "data", camera: { eye: { x: 1.6, y: -1.6, z: 1.1 } },
            xaxis: { visible: false }, yaxis: { visible: false }, zaxis: { visible: false } } }, AV.plotConfig);
        drawn += 1;
      } catch (err) {
        card.append(el("div", { class: "empty-note", text: String(err.message || err) }));
      }
    }));
    mark("views", drawn);
  }

  async function main() {
    document.getElementById("back").href = "/" + (listQuery ? "?" + listQuery : "");
    document.getElementById("title").textContent = "Compare " + names.join(", ");
    document.title = "Compare " + names.length + " designs \u00b7 AircraftVerse viewer";
    let details;
    try {
      details = await Promise.all(names.map((n) => AV.getJSON("/api/designs/" + encodeURIComponent(n))));
    } catch (err) { AV.showError(err); mark("loaded", "error"); return; }
    metrics(details);
    mark("loaded", "metrics");
    try { await trims(details); await views(details); } catch (err) { AV.showError(err); }
    mark("loaded", "all");
  }

  main();
})();
