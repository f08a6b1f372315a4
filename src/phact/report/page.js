// The reproduction report's script (inlined into index.html by phact.report.html): a figure
// shown whole on click, the folds around a link's target opened, every section folded or
// unfolded at once. The page reads without it; it only opens and enlarges.
(function () {
  "use strict";
  var dialog = document.getElementById("enlarged");
  var frame = dialog.querySelector(".frame");

  function show(node) {
    frame.replaceChildren(node);
    dialog.showModal();
    frame.scrollTo(0, 0);
  }

  // A report PNG is drawn at `data-density` pixels per CSS pixel: its native size is its
  // pixels over that. Shown at least at its native size, and larger up to its pixels where
  // the window has room.
  function enlargeImage(img) {
    var density = Number(img.dataset.density || "1");
    var native = img.naturalWidth / density;
    var room = window.innerWidth - 32;
    var big = new Image();
    big.alt = img.alt;
    big.className = "enlarged";
    big.width = Math.round(Math.max(native, Math.min(img.naturalWidth, room)));
    big.src = img.currentSrc || img.src;
    show(big);
  }

  document.querySelectorAll("figure.plot img").forEach(function (img) {
    img.addEventListener("click", function () { enlargeImage(img); });
  });

  document.querySelectorAll("button.enlarge").forEach(function (button) {
    button.addEventListener("click", function () {
      var figure = button.closest("figure");
      var svg = figure && figure.querySelector("svg");
      if (!svg) { return; }
      var copy = svg.cloneNode(true);
      var room = window.innerWidth - 32;
      var native = Number(svg.dataset.nativeWidth || svg.getBoundingClientRect().width);
      copy.style.width = Math.round(Math.max(native, Math.min(2 * native, room))) + "px";
      show(copy);
    });
  });

  dialog.querySelector(".close").addEventListener("click", function () { dialog.close(); });
  dialog.addEventListener("click", function (event) {
    if (event.target === dialog || event.target === frame) { dialog.close(); }
  });

  // Open every fold around the element a link points to, so that the browser scrolls to it
  // in view (a point of the agreement figure, a contents entry, a row's errata link).
  function reveal(id) {
    var target = id ? document.getElementById(id) : null;
    if (!target) { return null; }
    for (var node = target; node; node = node.parentElement) {
      if (node.tagName === "DETAILS") { node.open = true; }
    }
    return target;
  }

  document.addEventListener("click", function (event) {
    var link = event.target.closest ? event.target.closest("a") : null;
    var href = link ? link.getAttribute("href") : null;
    if (!href || href.charAt(0) !== "#") { return; }
    if (dialog.open) { dialog.close(); }
    var target = reveal(decodeURIComponent(href.slice(1)));
    if (target && location.hash === href) { target.scrollIntoView(); }
  });

  function fromHash() {
    var target = reveal(decodeURIComponent(location.hash.slice(1)));
    if (target) { target.scrollIntoView(); }
  }
  window.addEventListener("hashchange", fromHash);
  if (location.hash) { fromHash(); }

  document.querySelectorAll("button[data-fold]").forEach(function (button) {
    button.addEventListener("click", function () {
      var open = button.dataset.fold === "open";
      document.querySelectorAll("section.repro > details").forEach(function (d) {
        d.open = open;
      });
    });
  });
})();
