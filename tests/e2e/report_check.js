// Injected first into a copy of report.html by report_browser_test.cpp: records
// script errors, console.error calls and resources that fail to load, then on
// load appends its findings to the page as JSON, which chromium --dump-dom prints.
(function () {
  var problems = [];
  window.addEventListener("error", function (e) {
    var t = e.target;
    problems.push(t && t !== window
        ? "resource did not load: " + String(t.currentSrc || t.src || t.href || t.tagName).slice(0, 80)
        : "script error: " + e.message);
  }, true);
  window.addEventListener("unhandledrejection", function (e) { problems.push("unhandled rejection: " + e.reason); });
  var error = console.error;
  console.error = function () {
    problems.push("console.error: " + Array.prototype.join.call(arguments, " "));
    error.apply(console, arguments);
  };
  window.addEventListener("load", function () {
    var images = Array.prototype.slice.call(document.images);
    var out = document.createElement("pre");
    out.textContent = "FORESTINV_CHECK " + JSON.stringify({
      images: images.length,
      broken: images.filter(function (i) { return !i.complete || i.naturalWidth === 0; })
                    .map(function (i) { return i.alt || i.src.slice(0, 60); }),
      sizes: images.map(function (i) { return [i.naturalWidth, i.naturalHeight]; }),
      problems: problems,
      // Anything the page would fetch: a self-contained report has none.
      external: Array.prototype.slice.call(document.querySelectorAll("[src],[href]"))
          .map(function (e) { return e.getAttribute("src") || e.getAttribute("href"); })
          .filter(function (u) { return !/^(data:|#)/.test(u); }),
      text: document.body.innerText.length
    }) + " END_CHECK";
    document.body.appendChild(out);
  });
})();
