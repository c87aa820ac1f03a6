() => {
  // Boxes of the visible widgets, tables, plots, headings and messages (through shadow roots),
  // and every overlap, horizontal overflow and clipping among them.
  const SEL = ["input.bk-input", "select.bk-input", "textarea", ".bk-btn-group", ".noUi-target", "table",
               ".bk-Figure", "h1", "h2", "h3", ".rda-message", "label"];
  const items = [];
  const all = [];
  const walk = (root) => {
    for (const el of root.querySelectorAll("*")) {
      all.push(el);
      if (el.shadowRoot) walk(el.shadowRoot);
    }
  };
  walk(document);
  const parent = (el) => el.parentNode instanceof ShadowRoot ? el.parentNode.host : el.parentElement;
  const inside = (el, anc) => { for (let e = parent(el); e; e = parent(e)) if (e === anc) return true; return false; };
  const name = (el) => {
    const txt = (el.innerText || el.value || el.getAttribute("aria-label") || "").trim().slice(0, 40);
    let host = el; while (host && !(host.classList && [...host.classList].some(c => c.startsWith("rda-")))) host = parent(host);
    const tag = host ? [...host.classList].filter(c => c.startsWith("rda-")).join(".") : "";
    return `${el.tagName.toLowerCase()}${el.className && typeof el.className === "string" ? "." + el.className.split(" ")[0] : ""}`
           + (tag ? ` in .${tag}` : "") + (txt ? ` "${txt.replace(/\s+/g, " ")}"` : "");
  };
  const visible = (el) => {
    const r = el.getBoundingClientRect();
    if (r.width < 1 || r.height < 1) return false;
    for (let e = el; e; e = parent(e)) {
      const s = getComputedStyle(e);
      if (s.visibility === "hidden" || s.display === "none" || s.opacity === "0") return false;
    }
    return true;
  };
  for (const el of all) {
    if (!el.matches || !SEL.some(s => el.matches(s))) continue;
    if (el.closest && el.closest(".bk-Figure") && !el.matches(".bk-Figure")) continue;
    if (!visible(el)) continue;
    // a label's box is its text: a label that wraps an input is measured through the input
    if (el.matches("label") && el.querySelector("input, select, textarea")) continue;
    let inFig = false;
    for (let e = parent(el); e; e = parent(e)) if (e.matches && e.matches(".bk-Figure")) { inFig = true; break; }
    if (inFig) continue;
    const r = el.getBoundingClientRect();
    items.push({el, r});
  }
  const problems = [];
  const W = document.documentElement.clientWidth;
  for (const a of items) {
    if (a.r.right > W + 1 || a.r.left < -1)
      problems.push(`overflows the window (${Math.round(a.r.left)}..${Math.round(a.r.right)} of ${W} px): ${name(a.el)}`);
    let vertical = true;  // up to the nearest vertical scroll container (the page scrolls there)
    for (let e = parent(a.el); e; e = parent(e)) {
      if (!(e instanceof Element)) continue;
      const s = getComputedStyle(e);
      const rr = e.getBoundingClientRect();
      if (s.display === "contents" || (rr.width === 0 && rr.height === 0)) continue;  // no box of its own
      if (s.overflowY === "auto" || s.overflowY === "scroll") vertical = false;
      if (s.overflowX !== "visible" && (a.r.right > rr.right + 1 || a.r.left < rr.left - 1)) {
        problems.push(`clipped horizontally (${Math.round(a.r.left)}..${Math.round(a.r.right)} in ` +
                      `${Math.round(rr.left)}..${Math.round(rr.right)}, overflow-x ${s.overflowX}): ${name(a.el)}`);
        break;
      }
      if (vertical && s.overflowY === "hidden" && (a.r.bottom > rr.bottom + 1 || a.r.top < rr.top - 1)) {
        problems.push(`clipped vertically (${Math.round(a.r.top)}..${Math.round(a.r.bottom)} in ` +
                      `${Math.round(rr.top)}..${Math.round(rr.bottom)}): ${name(a.el)}`);
        break;
      }
    }
  }
  for (let i = 0; i < items.length; i++) {
    for (let j = i + 1; j < items.length; j++) {
      const a = items[i], b = items[j];
      if (inside(a.el, b.el) || inside(b.el, a.el)) continue;
      const w = Math.min(a.r.right, b.r.right) - Math.max(a.r.left, b.r.left);
      const h = Math.min(a.r.bottom, b.r.bottom) - Math.max(a.r.top, b.r.top);
      if (w > 1 && h > 1)
        problems.push(`overlap ${Math.round(w)} x ${Math.round(h)} px: ${name(a.el)} / ${name(b.el)}`);
    }
  }
  // tables wider than their pane (their own horizontal scroll bar)
  for (const el of all) {
    if (!(el instanceof Element) || !visible(el)) continue;
    const s = getComputedStyle(el);
    if ((s.overflowX === "auto" || s.overflowX === "scroll") && el.scrollWidth > el.clientWidth + 1)
      problems.push(`horizontal scroll (${el.scrollWidth} > ${el.clientWidth} px): ${name(el)}`);
  }
  return {count: items.length, problems};
}
