// The designs list: filters, free-text search, sorting and paging, all kept in the page URL (a view is a link).
"use strict";
(function () {
  const el = AV.el;
  const form = document.getElementById("filters");
  const head = document.querySelector("#designs thead tr");
  const body = document.querySelector("#designs tbody");
  const limitSelect = document.getElementById("limit");
  let columns = [];
  let total = 0;
  let timer = null;
  let loading = 0;
  // the selection lives in this tab (sessionStorage), so it survives paging, filtering and the design pages
  const selection = new Set(JSON.parse(sessionStorage.getItem("av-selection") || "[]"));
  const MAX_COMPARED = 4;

  function saveSelection() {
    sessionStorage.setItem("av-selection", JSON.stringify([...selection]));
    const n = selection.size;
    document.getElementById("selected").textContent = n ? n + " selected" : "select designs with the boxes";
    document.getElementById("compare").disabled = n < 2 || n > MAX_COMPARED;
    document.getElementById("compare").title = n > MAX_COMPARED ? "compare 2 to " + MAX_COMPARED + " designs" : "";
    document.getElementById("zip").disabled = n < 1;
    document.getElementById("clear-selection").disabled = n < 1;
    for (const box of body.querySelectorAll("input.pick")) box.checked = selection.has(box.dataset.name);
  }

  function params() { return new URLSearchParams(location.search); }

  function go(p, replace) {
    const url = "/" + (p.toString() ? "?" + p.toString() : "");
    if (replace) history.replaceState(null, "", url); else history.pushState(null, "", url);
    load();
  }

  function formKeys() {
    const keys = ["q"];
    for (const c of columns) {
      if (c.kind === "choice" || c.kind === "parts" || c.kind === "count") keys.push(c.key);
      if (c.kind === "count" || c.kind === "number") keys.push(c.key + "_min", c.key + "_max");
    }
    return keys;
  }

  function fromForm() {
    const p = params();
    for (const key of formKeys()) p.delete(key);
    p.delete("offset");
    const q = document.getElementById("q").value.trim();
    if (q) p.set("q", q);
    for (const node of form.querySelectorAll("[data-key]")) {
      if (node.tagName === "SELECT") {
        for (const opt of node.selectedOptions) if (opt.value !== "") p.append(node.dataset.key, opt.value);
      } else if (node.value.trim() !== "") {
        p.set(node.dataset.key + "_" + node.dataset.side, node.value.trim());
      }
    }
    return p;
  }

  function toForm() {
    const p = params();
    document.getElementById("q").value = p.get("q") || "";
    for (const node of form.querySelectorAll("[data-key]")) {
      if (node.tagName === "SELECT") {
        const wanted = new Set(p.getAll(node.dataset.key));
        for (const opt of node.options) opt.selected = wanted.has(opt.value);
        if (!node.multiple && !wanted.size) node.value = "";
      } else {
        node.value = p.get(node.dataset.key + "_" + node.dataset.side) || "";
      }
    }
    const limit = p.get("limit") || "50";
    if (![...limitSelect.options].some((o) => o.value === limit)) limitSelect.append(el("option", { value: limit, text: limit }));
    limitSelect.value = limit;
  }

  function buildFilters() {
    for (const c of columns) {
      if (c.key === "name") continue;
      const label = c.label + (c.unit ? " [" + c.unit + "]" : "");
      if (c.kind === "choice" || c.kind === "parts") {
        if (!c.choices.length) continue;  // e.g. no design has a wing: nothing to choose
        const hint = c.kind === "parts" ? "designs that have any of the chosen (ctrl/shift-click for several)"
          : "ctrl/shift-click to choose several";
        const select = el("select", { multiple: true, size: Math.min(4, Math.max(2, c.choices.length)),
          "data-key": c.key, id: "f-" + c.key, title: hint },
          c.choices.map((v) => el("option", { value: v, text: v })));
        select.addEventListener("change", () => go(fromForm()));
        form.append(el("div", { class: "f" + (c.listed ? "" : " part") }, [el("label", { for: "f-" + c.key, text: label }), select]));
      } else {
        const hint = c.min === null ? "" : AV.fmt(c.min) + " … " + AV.fmt(c.max);
        const box = (side) => {
          const input = el("input", { type: "number", step: "any", "data-key": c.key, "data-side": side,
            id: "f-" + c.key + "-" + side, placeholder: side, title: hint });
          input.addEventListener("change", () => go(fromForm()));
          return input;
        };
        const parts = [box("min"), " \u2013 ", box("max")];
        if (c.kind === "count") {  // an exact count too (wings = 2)
          const exact = el("select", { "data-key": c.key, id: "f-" + c.key + "-eq", title: "exactly" },
            [el("option", { value: "", text: "= any" }), ...c.choices.map((v) => el("option", { value: v, text: "= " + v }))]);
          exact.addEventListener("change", () => go(fromForm()));
          parts.push(" ", exact);
        }
        form.append(el("div", { class: "f" + (c.listed ? "" : " part") }, [el("label", { text: label }), el("span", {}, parts)]));
      }
    }
    document.getElementById("q").addEventListener("input", () => {
      clearTimeout(timer);
      timer = setTimeout(() => go(fromForm(), true), 300);
    });
    form.addEventListener("submit", (ev) => { ev.preventDefault(); go(fromForm()); });
  }

  function buildHeader() {
    head.append(el("th", { class: "pick-col", text: "" }));
    head.append(el("th", { class: "thumb-col", text: "" }));
    for (const c of columns.filter((x) => x.listed)) {
      const th = el("th", { "data-key": c.key, title: "sort by " + c.label,
        text: c.label + (c.unit ? " [" + c.unit + "]" : "") });
      th.addEventListener("click", () => {
        const p = params();
        const same = (p.get("sort") || "k") === c.key;
        p.set("sort", c.key);
        p.set("order", same && (p.get("order") || "asc") === "asc" ? "desc" : "asc");
        p.delete("offset");
        go(p);
      });
      head.append(th);
    }
  }

  function chips() {
    const box = document.getElementById("chips");
    box.textContent = "";
    const p = params();
    if (p.get("lasso")) {  // a lasso drawn on a dataset scatter
      const [xk, yk] = p.get("lasso").split(",");
      const label = (key) => (columns.find((c) => c.key === key) || { label: key }).label;
      const remove = el("button", { type: "button", title: "remove", text: "\u00d7" });
      remove.addEventListener("click", () => { const q = params(); q.delete("lasso"); q.delete("offset"); go(q); });
      box.append(el("span", { class: "chip", id: "lasso-chip" }, ["inside a lasso on " + label(xk) + " \u00d7 " + label(yk) + " ", remove]));
    }
    for (const c of columns) {
      if (c.kind !== "count" || p.getAll(c.key).length < 2) continue;  // one value: its select shows it
      for (const v of p.getAll(c.key)) {
        const remove = el("button", { type: "button", title: "remove", text: "\u00d7" });
        remove.addEventListener("click", () => {
          const q = params();
          const rest = q.getAll(c.key).filter((x) => x !== v);
          q.delete(c.key);
          for (const x of rest) q.append(c.key, x);
          q.delete("offset");
          go(q);
        });
        box.append(el("span", { class: "chip" }, [c.label + " = " + v + " ", remove]));
      }
    }
  }

  function render(page, p) {
    body.textContent = "";
    const listQuery = p.toString();
    for (const row of page.rows) {
      const tr = el("tr", { "data-name": row.name });
      const pick = el("input", { type: "checkbox", class: "pick", "data-name": row.name, title: "select",
        "aria-label": "select " + row.name });
      pick.checked = selection.has(row.name);
      pick.addEventListener("change", () => {
        if (pick.checked) selection.add(row.name); else selection.delete(row.name);
        saveSelection();
      });
      tr.append(el("td", { class: "pick" }, pick));
      tr.append(el("td", { class: "thumb" }, el("img", { loading: "lazy", alt: "", width: 40, height: 40,
        src: "/thumbs/" + encodeURIComponent(row.name) + ".svg" })));
      for (const c of columns.filter((x) => x.listed)) {
        const value = row[c.key];
        if (c.key === "name") {
          tr.append(el("td", { class: "name", title: row.name }, el("a", { href: AV.designURL(row.name, listQuery), text: row.name })));
        } else {
          tr.append(el("td", { class: c.kind === "count" || c.kind === "number" ? "num" : "",
            "data-key": c.key, text: AV.fmt(value) }));
        }
      }
      body.append(tr);
    }
    total = page.total;
    if (page.offset !== (parseInt(p.get("offset") || "0", 10) || 0)) {  // past the end: the server gave the last page
      const fixed = new URLSearchParams(p);
      if (page.offset) fixed.set("offset", String(page.offset)); else fixed.delete("offset");
      history.replaceState(null, "", "/" + (fixed.toString() ? "?" + fixed.toString() : ""));
    }
    const first = page.total ? page.offset + 1 : 0;
    const last = Math.min(page.offset + page.rows.length, page.total);
    document.getElementById("count").textContent = page.total
      ? "designs " + first + "\u2013" + last + " of " + page.total : "no design matches";
    document.getElementById("first").disabled = document.getElementById("prev").disabled = page.offset <= 0;
    document.getElementById("next").disabled = document.getElementById("last").disabled = last >= page.total;
    const sort = p.get("sort") || "k";
    const order = p.get("order") || "asc";
    for (const th of head.querySelectorAll("th[data-key]")) {
      th.className = th.dataset.key === sort ? "sorted-" + order : "";
    }
  }

  function downloads(p) {
    const q = new URLSearchParams(p);
    q.delete("limit"); q.delete("offset");
    const tail = q.toString() ? "?" + q.toString() : "";
    document.getElementById("csv").href = "/api/designs.csv" + tail;
    document.getElementById("parquet").href = "/api/designs.parquet" + tail;
    const statuses = p.getAll("status");
    document.getElementById("flying").checked = statuses.length === 1 && statuses[0] === "ok";
  }

  async function load() {
    const p = params();
    toForm();
    chips();
    downloads(p);
    const ticket = ++loading;
    try {
      const page = await AV.getJSON("/api/designs?" + p.toString());
      if (ticket !== loading) return;
      AV.clearError();
      render(page, p);
      document.body.dataset.loaded = String(ticket);
    } catch (err) {
      if (ticket !== loading) return;
      AV.showError(err);
      body.textContent = "";
      document.getElementById("count").textContent = "";
      document.body.dataset.loaded = String(ticket);
    }
  }

  function step(where) {
    const p = params();
    const limit = parseInt(p.get("limit") || "50", 10) || 50;
    const offset = parseInt(p.get("offset") || "0", 10) || 0;
    let next = offset;
    if (where === "first") next = 0;
    if (where === "prev") next = Math.max(0, offset - limit);
    if (where === "next") next = offset + limit;
    if (where === "last") next = Math.max(0, Math.floor((total - 1) / limit) * limit);
    if (next) p.set("offset", String(next)); else p.delete("offset");
    go(p);
  }

  async function init() {
    try {
      columns = await AV.getJSON("/api/columns");
    } catch (err) { AV.showError(err); return; }
    buildFilters();
    buildHeader();
    for (const id of ["first", "prev", "next", "last"]) document.getElementById(id).addEventListener("click", () => step(id));
    limitSelect.addEventListener("change", () => {
      const p = params(); p.set("limit", limitSelect.value); p.delete("offset"); go(p);
    });
    document.getElementById("reset").addEventListener("click", () => go(new URLSearchParams()));
    document.getElementById("flying").addEventListener("change", (ev) => {
      const p = params();
      p.delete("status"); p.delete("offset");
      if (ev.target.checked) p.set("status", "ok");
      go(p);
    });
    document.getElementById("compare").addEventListener("click", () => {
      location.href = AV.compareURL([...selection], location.search.slice(1));
    });
    document.getElementById("zip").addEventListener("click", () => {
      location.href = "/api/designs.zip?designs=" + encodeURIComponent([...selection].join(","));
    });
    document.getElementById("clear-selection").addEventListener("click", () => { selection.clear(); saveSelection(); });
    saveSelection();
    window.addEventListener("popstate", load);
    load();
  }

  init();
})();
