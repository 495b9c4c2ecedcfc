// The dataset page: propeller and wing counts and the four metric scatters, coloured by any metric; a click on a
// point opens the design, a box or lasso selection lists the designs inside it.
"use strict";
(function () {
  const el = AV.el;
  const colourSelect = document.getElementById("colour");
  const flying = document.getElementById("flying");
  const state = new URLSearchParams(location.search);  // colour=KEY, flying=1: the page's view, kept in its URL

  function panel(id, title) {
    const plot = el("div", { id, class: "plot" });
    document.getElementById("plots").append(el("div", { class: "card plot-card" }, [el("h3", { text: title }), plot]));
    return plot;
  }

  function keepState() {
    const q = new URLSearchParams();
    if (colourSelect.value) q.set("colour", colourSelect.value);
    if (flying.checked) q.set("flying", "1");
    history.replaceState(null, "", "/dataset" + (q.toString() ? "?" + q.toString() : ""));
  }

  async function main() {
    let s, Plotly;
    try { [s, Plotly] = await Promise.all([AV.getJSON("/api/stats"), AV.plotly]); } catch (err) { AV.showError(err); return; }
    document.getElementById("title").textContent = "Dataset: " + s.shown + " of " + s.designs + " designs";
    document.getElementById("summary").textContent = s.table;
    const series = Object.fromEntries(s.series.map((v) => [v.key, v]));
    for (const v of s.series) colourSelect.append(el("option", { value: v.key, text: AV.axisLabel(v) }));
    if (series[state.get("colour")]) colourSelect.value = state.get("colour");
    flying.checked = state.get("flying") === "1";
    const drawn = [];
    for (const c of s.counts) {
      const div = panel("count-" + c.key, "Number of " + c.label);
      drawn.push(Plotly.newPlot(div, [{ type: "bar", x: c.values.map(String), y: c.counts,
        text: c.counts.map(String), textposition: "outside", cliponaxis: false, marker: { color: "#4c72b0" }, hoverinfo: "x+y" }],
      { margin: { l: 50, r: 10, t: 20, b: 40 }, xaxis: { type: "category", title: { text: c.label } },
        yaxis: { title: { text: "designs" } } }, AV.plotConfig));
    }
    const scatters = [];
    const config = Object.assign({}, AV.plotConfig, { modeBarButtonsToAdd: ["select2d", "lasso2d"] });
    const many = s.names.length > 2000;
    const type = s.names.length > 5000 ? "scattergl" : "scatter";
    function trace(xk, yk) {
      const keep = s.names.map((_, i) => !flying.checked || s.status[i] === "ok");
      const pick = (values) => values.filter((_, i) => keep[i]);
      const x = series[xk], y = series[yk];
      const colour = series[colourSelect.value];
      const marker = { size: many ? 3 : 6, opacity: many ? 0.4 : 0.75, color: "#2b5d8a" };
      if (colour) Object.assign(marker, { color: pick(colour.values), colorscale: "Viridis", showscale: true,
        colorbar: { title: { text: AV.axisLabel(colour), side: "right" }, thickness: 10 } });
      return { type, mode: "markers", x: pick(x.values), y: pick(y.values), customdata: pick(s.names),
        hovertemplate: "%{customdata}<br>" + x.label + " %{x}<br>" + y.label + " %{y}<extra></extra>", marker };
    }
    for (const [xk, yk] of s.scatters) {
      const x = series[xk], y = series[yk];
      const div = panel("scatter-" + xk + "-" + yk, y.label + " vs " + x.label);
      scatters.push([div, xk, yk]);
      drawn.push(Plotly.newPlot(div, [trace(xk, yk)], { margin: { l: 60, r: 10, t: 10, b: 45 }, hovermode: "closest",
        dragmode: "zoom", xaxis: { title: { text: AV.axisLabel(x) } }, yaxis: { title: { text: AV.axisLabel(y) } } },
      config).then(() => {
        div.on("plotly_click", (ev) => {
          const point = ev && ev.points && ev.points[0];
          if (point && typeof point.customdata === "string") location.href = AV.designURL(point.customdata, "");
        });
        div.on("plotly_selected", (ev) => {
          const box = document.getElementById("picked");
          box.textContent = "";
          if (!ev || (!ev.range && !ev.lassoPoints)) return;
          const q = new URLSearchParams();
          if (ev.range) {  // a box: two ranges
            const [x0, x1] = ev.range.x, [y0, y1] = ev.range.y;
            q.set(xk + "_min", String(Math.min(x0, x1))); q.set(xk + "_max", String(Math.max(x0, x1)));
            q.set(yk + "_min", String(Math.min(y0, y1))); q.set(yk + "_max", String(Math.max(y0, y1)));
          } else {  // a lasso: its polygon, thinned to at most 64 corners
            const xs = ev.lassoPoints.x, ys = ev.lassoPoints.y;
            const step = Math.max(1, Math.ceil(xs.length / 64));
            const corners = [];
            for (let i = 0; i < xs.length; i += step) corners.push(+xs[i].toPrecision(6), +ys[i].toPrecision(6));
            if (corners.length < 6) return;
            q.set("lasso", [xk, yk, ...corners].join(","));
          }
          if (flying.checked) q.set("status", "ok");
          const n = ev.points ? ev.points.length : 0;
          box.append(el("a", { id: "picked-link", href: "/?" + q.toString(), text: "list the " + n + " selected designs" }));
        });
      }));
    }
    const redraw = () => {
      keepState();
      for (const [div, xk, yk] of scatters) Plotly.react(div, [trace(xk, yk)], div.layout, config);
    };
    colourSelect.addEventListener("change", redraw);
    flying.addEventListener("change", redraw);
    await Promise.all(drawn);
    document.body.dataset.plots = String(drawn.length);
  }

  main();
})();
