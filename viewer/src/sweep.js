// A sweep folder's page: its points as a sortable table and a scatter of
// any two numeric columns; a point whose trajectory was kept links to its
// own replay page.
export function sweepPage(data, root) {
  // Every name and value is data: it goes into the page as text (textContent),
  // never as HTML, so a parameter such as '<img onerror=...>' shows as written.
  const cols = data.columns;
  let rows = data.rows.slice();
  let sortKey = null, sortDir = 1;
  const el = (tag, text, attrs = {}) => {
    const e = document.createElement(tag);
    if (text !== undefined) e.textContent = String(text);
    for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
    return e;
  };
  root.replaceChildren();
  root.append(el("h2", data.title));
  const pick = el("p");
  pick.append("x ", el("select", undefined, { id: "sx" }), " y ", el("select", undefined, { id: "sy" }));
  root.append(pick, el("canvas", undefined, { id: "scatter", width: "640", height: "360" }),
              el("div", undefined, { id: "table" }));
  const numeric = cols.filter((c) => rows.some((r) => typeof r[c] === "number"));
  for (const id of ["sx", "sy"]) {
    const sel = root.querySelector("#" + id);
    sel.replaceChildren(...numeric.map((c) => el("option", c, { value: c })));
    sel.onchange = draw;
  }
  // the x axis: the first numeric varied parameter (a categorical one, such as gait, plots nothing)
  root.querySelector("#sx").value = numeric.includes(data.x) ? data.x : numeric[0];
  root.querySelector("#sy").value = data.y || numeric[Math.min(1, numeric.length - 1)];
  const unit = (c) => (data.units[c] ? ` [${data.units[c]}]` : "");
  // a replay link is a page beside this one: viewer-<16 hex digits>.html, nothing else
  const safeLink = (href) => typeof href === "string" && /^viewer-[0-9a-f]{16}\.html$/.test(href);

  function table() {
    const t = el("table"), head = el("tr");
    for (const c of cols) {
      const th = el("th", c + unit(c) + (c === sortKey ? (sortDir > 0 ? " \u25b2" : " \u25bc") : ""));
      th.dataset.c = c;
      th.onclick = () => sortBy(c);
      head.append(th);
    }
    t.append(head);
    for (const r of rows) {
      const tr = el("tr");
      for (const c of cols) {
        const v = r[c];
        const text = typeof v === "number" ? Number(v.toPrecision(4)) : v ?? "-";
        const td = el("td");
        if (c === "point_id" && safeLink(r.replay)) td.append(el("a", text, { href: r.replay }));
        else td.textContent = String(text);
        tr.append(td);
      }
      t.append(tr);
    }
    root.querySelector("#table").replaceChildren(t);
  }

  function sortBy(c) {
    sortDir = sortKey === c ? -sortDir : 1;
    sortKey = c;
    rows.sort((a, b) => {
      const x = a[c], y = b[c];
      if (x === y) return 0;
      if (x === null || x === undefined) return 1;
      if (y === null || y === undefined) return -1;
      return (x < y ? -1 : 1) * sortDir;
    });
    table();
  }

  function draw() {
    const c = root.querySelector("#scatter"), ctx = c.getContext("2d");
    const xk = root.querySelector("#sx").value, yk = root.querySelector("#sy").value;
    const pts = rows.filter((r) => typeof r[xk] === "number" && typeof r[yk] === "number");
    ctx.fillStyle = "#fff";
    ctx.fillRect(0, 0, c.width, c.height);
    if (!pts.length) return;
    const xs = pts.map((r) => r[xk]), ys = pts.map((r) => r[yk]);
    const [x0, x1] = [Math.min(...xs), Math.max(...xs)], [y0, y1] = [Math.min(...ys), Math.max(...ys)];
    const X = (v) => 50 + ((v - x0) / (x1 - x0 || 1)) * (c.width - 70);
    const Y = (v) => c.height - 30 - ((v - y0) / (y1 - y0 || 1)) * (c.height - 50);
    ctx.fillStyle = "#1f77b4";
    for (const r of pts) { ctx.beginPath(); ctx.arc(X(r[xk]), Y(r[yk]), 3, 0, 2 * Math.PI); ctx.fill(); }
    ctx.fillStyle = "#333";
    ctx.font = "12px sans-serif";
    ctx.fillText(xk + unit(xk) + ` (${x0.toPrecision(3)} – ${x1.toPrecision(3)})`, 50, c.height - 8);
    ctx.save();
    ctx.translate(14, c.height - 30);
    ctx.rotate(-Math.PI / 2);
    ctx.fillText(yk + unit(yk) + ` (${y0.toPrecision(3)} – ${y1.toPrecision(3)})`, 0, 0);
    ctx.restore();
    c.dataset.points = String(pts.length);
  }

  table();
  draw();
  return { ready: true, kind: "sweep", rows: () => rows.length, sortBy, order: (c) => rows.map((r) => r[c]),
           scatterPoints: () => Number(root.querySelector("#scatter").dataset.points || 0) };
}
