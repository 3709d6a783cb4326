// The timeline of a pile report: the slider, the buttons and the keyboard (left/right
// arrows: one cycle; Page Up/Down: ten; Home/End) choose a cycle; its picture, caption,
// evidence, units and the plot's cursor follow. Reads only fields it knows, so data from a
// newer trace (more fields, more events) does not break it.
"use strict";
(function () {
  const data = JSON.parse(document.getElementById("timeline-data").textContent);
  const frames = data.frames;
  const $ = (id) => document.getElementById(id);
  const slider = $("slider");
  const fmt = (x, d) => (typeof x === "number" ? x.toFixed(d) : "–");
  let current = 0;

  function cell(tr, text) {
    const td = document.createElement("td");
    td.textContent = text;
    tr.appendChild(td);
    return td;
  }

  function evidence(f) {
    const body = $("evidence");
    body.textContent = "";
    const e = f.record.evaluation;
    if (!e) {
      const tr = document.createElement("tr");
      cell(tr, "no push evaluated in this cycle").colSpan = 2;
      body.appendChild(tr);
      return;
    }
    const rows = [
      ["topology", e.topology],
      ["matched unit", e.matched_unit == null ? "none" : e.matched_unit],
      ["match fraction", fmt(e.match_fraction, 2)],
      ["moved", e.translation == null ? "–" : fmt(e.translation * 100, 1) + " cm, " + fmt(e.rotation_deg, 1) + "°"],
      ["motion class", e.motion],
      ["candidate transforms", e.candidates],
      ["ratio of this push", fmt(e.ratio, 3)],
      ["cumulative ratio after it", fmt(e.cumulative_ratio, 3)],
    ];
    for (const [k, v] of rows) {
      const tr = document.createElement("tr");
      cell(tr, k);
      cell(tr, String(v));
      body.appendChild(tr);
    }
  }

  function units(f) {
    const body = $("units");
    body.textContent = "";
    const target = f.record.target ? f.record.target.unit : null;
    for (const u of f.record.units || []) {
      const tr = document.createElement("tr");
      if (u.id === target) tr.className = "target";
      const sw = document.createElement("span");
      sw.className = "swatch";
      sw.style.background = data.palette[u.id % data.palette.length];
      cell(tr, "").appendChild(sw);
      cell(tr, u.id + (u.id === target ? " (target)" : ""));
      cell(tr, fmt(u.area * 1e4, 1));
      cell(tr, fmt(u.height * 100, 1));
      body.appendChild(tr);
    }
  }

  function show(k) {
    current = Math.max(0, Math.min(frames.length - 1, k));
    const f = frames[current];
    slider.value = String(current);
    $("position").textContent = "cycle " + f.record.cycle + " (" + (current + 1) + " of " + frames.length + ")";
    if (f.picture != null) $("frame").src = data.pictures[f.picture];
    $("caption-cycle").textContent = "Cycle " + f.record.cycle + " (t = " + fmt(f.record.time, 1) + " s): ";
    $("caption-decision").textContent = f.decision;
    $("caption-why").textContent = f.why;
    const explained = $("explained");
    explained.textContent = (f.record.explained || []).join("\n");
    explained.hidden = explained.textContent === "";
    evidence(f);
    units(f);
    const other = $("other");
    const extra = f.record.other || [];
    other.textContent = extra.map((o) => JSON.stringify(o)).join("\n");
    other.hidden = extra.length === 0;
    const plot = $("ratio-plot");
    const cursor = $("cursor");
    if (plot && cursor) {
      const x = Number(plot.dataset.x0) + (f.record.cycle - 1) * Number(plot.dataset.dx);
      cursor.setAttribute("x1", x);
      cursor.setAttribute("x2", x);
    }
    document.body.dataset.cycle = String(f.record.cycle);
  }

  slider.max = String(Math.max(0, frames.length - 1));
  slider.addEventListener("input", () => show(Number(slider.value)));
  $("prev").addEventListener("click", () => show(current - 1));
  $("next").addEventListener("click", () => show(current + 1));
  document.addEventListener("keydown", (ev) => {
    const step = { ArrowRight: 1, ArrowDown: 1, ArrowLeft: -1, ArrowUp: -1, PageDown: 10, PageUp: -10 }[ev.key];
    if (ev.target === slider && step !== undefined && Math.abs(step) === 1) return; // the slider moves itself
    if (step !== undefined) show(current + step);
    else if (ev.key === "Home") show(0);
    else if (ev.key === "End") show(frames.length - 1);
    else return;
    ev.preventDefault();
  });
  if (frames.length > 0) show(0);
  else $("caption-why").textContent = "the episode has no cycles";
})();
