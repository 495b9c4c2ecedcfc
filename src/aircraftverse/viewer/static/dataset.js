// The dataset page: propeller and wing counts and the four metric scatters; a click on a point opens the design.
"use strict";
(function () {
  const el = AV.el;

  function panel(id) {
    const div = el("div", { id, class: "plot small card" });
    document.getElementById("plots").append(div);
    return div;
  }

  async function main() {
    let s, Plotly;
    try { [s, Plotly] = await Promise.all([AV.getJSON("/api/stats"), AV.plotly]); } catch (err) { AV.showError(err); return; }
    document.getElementById("title").textContent = "Dataset: " + s.shown + " of " + s.designs + " designs";
    document.getElementById("summary").textContent = s.table;
    const drawn = [];
    for (const c of s.counts) {
      drawn.push(Plotly.newPlot(panel("count-" + c.key), [{ type: "bar", x: c.values.map(String), y: c.counts,
        text: c.counts.map(String), textposition: "outside", marker: { color: "#4c72b0" }, hoverinfo: "x+y" }],
      { title: { text: "Number of " + c.label, x: 0.02, xanchor: "left" }, margin: { l: 50, r: 10, t: 40, b: 40 },
        xaxis: { type: "category", title: { text: c.label } }, yaxis: { title: { text: "designs" } } }, AV.plotConfig));
    }
    const series = Object.fromEntries(s.series.map((v) => [v.key, v]));
    const type = s.names.length > 5000 ? "scattergl" : "scatter";
    for (const [xk, yk] of s.scatters) {
      const x = series[xk], y = series[yk];
      const label = (v) => v.label + (v.unit ? " [" + v.unit + "]" : "");
      const div = panel("scatter-" + xk + "-" + yk);
      drawn.push(Plotly.newPlot(div, [{ type, mode: "markers", x: x.values, y: y.values, customdata: s.names,
        hovertemplate: "%{customdata}<br>" + x.label + " %{x}<br>" + y.label + " %{y}<extra></extra>",
        marker: { size: s.names.length > 2000 ? 3 : 6, opacity: s.names.length > 2000 ? 0.4 : 0.75, color: "#2b5d8a" } }],
      { title: { text: y.label + " vs " + x.label, x: 0.02, xanchor: "left" }, margin: { l: 60, r: 10, t: 40, b: 45 }, hovermode: "closest",
        xaxis: { title: { text: label(x) } }, yaxis: { title: { text: label(y) } } }, AV.plotConfig).then(() => {
        div.on("plotly_click", (ev) => {
          const point = ev && ev.points && ev.points[0];
          if (point && typeof point.customdata === "string") location.href = AV.designURL(point.customdata, "");
        });
      }));
    }
    await Promise.all(drawn);
    document.body.dataset.plots = String(drawn.length);
  }

  main();
})();
