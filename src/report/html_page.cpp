// The HTML report's page: head, the kind's summary and charts, the parameters, the machine,
// the chart library and the page's own script (the charts and its self-check).
#include <fmt/format.h>

#include <algorithm>

#include "html_detail.hpp"
#include "json_text.hpp"
#include "rotsync/version.hpp"

#ifdef ROTSYNC_HAVE_REPORT_ASSETS
namespace rotsync::report::detail {
/// The chart library's file of that name (generated/report_assets.cpp, cmake/embed_files.cmake).
std::string_view chart_asset(std::string_view name);
}  // namespace rotsync::report::detail
#endif

namespace rotsync::report::detail {
namespace {

/// JSON safe inside <script>: no "</" sequence.
std::string script_json(const nlohmann::json& j) {
  std::string o;
  for (char c : detail::json_text(j)) {
    if (c == '<')
      o += "\\u003c";
    else
      o += c;
  }
  return o;
}

/// A parameter's value as text: numbers with 10 significant digits (no 4500.000000000001).
std::string param_text(const nlohmann::json& v) {
  if (v.is_number_float()) return fmt::format("{:.10g}", v.get<double>());
  if (v.is_string()) return v.get<std::string>();
  if (v.is_array() && v.size() <= 8 &&
      std::all_of(v.begin(), v.end(), [](const auto& x) { return x.is_number(); })) {
    std::string t;
    for (const auto& x : v) t += (t.empty() ? "" : ", ") + param_text(x);
    return t;
  }
  return detail::json_text(v);
}

/// The keys a kind's tables show already (not repeated in the parameters).
bool tabled(const std::string& key) {
  return key == "axis_loads" || key == "limit_violations" || key == "worst_blocks";
}

constexpr const char* k_page_css = R"(
body{font-family:system-ui,sans-serif;margin:1.5em;color:#222;max-width:1200px}
table.params td{max-width:900px;overflow-wrap:anywhere}
h1{font-size:1.4em}h2{font-size:1.15em;margin-top:1.6em;border-bottom:1px solid #ccc}
table{border-collapse:collapse;font-size:.85em}td,th{border:1px solid #ccc;padding:2px 6px}
td.num{text-align:right;font-variant-numeric:tabular-nums}th{background:#f3f3f3}
.chart{margin:1em 0}.note{color:#555;font-size:.85em}pre{background:#f7f7f7;padding:.6em;overflow:auto;font-size:.8em}
.xy-title{font-weight:600;text-align:center;font-size:.95em;margin-bottom:.3em}
)";

constexpr const char* k_page_js = R"(
(function(){
  var errors = [];
  window.addEventListener('error', function(e){ errors.push(String(e.message)); });
  var data = JSON.parse(document.getElementById('rotsync-data').textContent);
  var colors = ['#1f77b4','#d62728','#2ca02c','#ff7f0e','#9467bd','#8c564b'];
  var charts = [];
  function width(){ return Math.min(1100, window.innerWidth - 60) || 900; }
  function labelPoints(c){
    return function(u){
      if (!c.point_labels) return;
      var g = u.ctx; g.save(); g.fillStyle = '#333'; g.font = Math.round(11 * devicePixelRatio) + 'px sans-serif';
      c.point_labels.forEach(function(ls, s){
        if (!ls) return;
        ls.forEach(function(t, i){
          var v = u.data[s + 1][i]; if (t == null || v == null) return;
          g.fillText(t, u.valToPos(u.data[0][i], 'x', true) + 6, u.valToPos(v, 'y', true) - 5);
        });
      });
      g.restore();
    };
  }
  function make(el, c){
    var series = [{label: c.x_label}];
    for (var i = 0; i < c.labels.length; i++) {
      var col = c.colors && c.colors[i] ? c.colors[i] : colors[i % colors.length];
      series.push({label: c.labels[i], stroke: col, width: 1.5,
                   scale: c.scales ? c.scales[i] : 'y',
                   dash: c.dashes && c.dashes[i] ? [6, 6] : undefined, spanGaps: !!c.span_gaps,
                   points: c.points_only ? {show: true, size: 9, fill: col} : undefined,
                   paths: c.points_only && c.points_only[i] ? function(){ return null; } : undefined});
    }
    var axes = [{label: c.x_label}, {label: c.y_label, scale: 'y'}];
    if (c.y2_label) axes.push({label: c.y2_label, scale: 'y2', side: 1, grid: {show: false}});
    var scales = {x: {time: false}};
    if (c.y_range) scales.y = {auto: false, range: c.y_range};
    if (c.log_y) scales.y = {distr: 3, log: 10};
    if (c.x_range) scales.x = {time: false, auto: false, range: c.x_range};
    var opts = {title: c.title, width: width(), height: 320, series: series, axes: axes, scales: scales,
                cursor: {drag: {x: true, y: true}}, hooks: {draw: [labelPoints(c)]}};
    var u = new uPlot(opts, [c.x].concat(c.y), el);
    charts.push(u);
  }
  // The tip in the XY plane, each point coloured by its value (blue low, red high), equal scales.
  function ramp(f){
    var a = [31,119,180], b = [255,191,0], d = [214,39,40], p = f < 0.5 ? a : b, q = f < 0.5 ? b : d, t = f < 0.5 ? 2*f : 2*f - 1;
    return 'rgb(' + [0,1,2].map(function(k){ return Math.round(p[k] + (q[k] - p[k]) * t); }).join(',') + ')';
  }
  function makeXY(el, c){
    var W = width(), H = 460, L = 70, R = 110, T = 10, B = 45;
    var h = document.createElement('div'); h.className = 'xy-title'; h.textContent = c.title; el.appendChild(h);
    var cv = document.createElement('canvas'); cv.width = W; cv.height = H; el.appendChild(cv);
    var g = cv.getContext('2d');
    var x0 = Math.min.apply(null, c.x), x1 = Math.max.apply(null, c.x), y0 = Math.min.apply(null, c.y), y1 = Math.max.apply(null, c.y);
    var cmax = Math.max.apply(null, c.c.concat([1e-12]));
    var s = Math.min((W - L - R) / Math.max(x1 - x0, 1e-9), (H - T - B) / Math.max(y1 - y0, 1e-9));
    var ox = L + ((W - L - R) - s * (x1 - x0)) / 2, oy = H - B - ((H - T - B) - s * (y1 - y0)) / 2;
    function px(x){ return ox + s * (x - x0); } function py(y){ return oy - s * (y - y0); }
    g.fillStyle = '#fff'; g.fillRect(0, 0, W, H); g.strokeStyle = '#999'; g.strokeRect(L, T, W - L - R, H - T - B);
    g.fillStyle = '#222'; g.font = '12px sans-serif';
    for (var k = 0; k <= 4; k++) {
      var xv = x0 + (x1 - x0) * k / 4, yv = y0 + (y1 - y0) * k / 4;
      g.fillText(xv.toFixed(1), px(xv) - 12, H - B + 16); g.fillText(yv.toFixed(1), L - 48, py(yv) + 4);
    }
    g.fillText(c.x_label, L + (W - L - R) / 2 - 30, H - 8);
    g.save(); g.translate(14, T + (H - T - B) / 2 + 30); g.rotate(-Math.PI / 2); g.fillText(c.y_label, 0, 0); g.restore();
    for (var i = 0; i < c.x.length; i++) { g.fillStyle = ramp(c.c[i] / cmax); g.fillRect(px(c.x[i]) - 1.5, py(c.y[i]) - 1.5, 3, 3); }
    for (var j = 0; j < 100; j++) { g.fillStyle = ramp(j / 99); g.fillRect(W - R + 30, H - B - (j + 1) * (H - T - B) / 100, 16, (H - T - B) / 100 + 1); }
    g.fillStyle = '#222'; g.fillText('0', W - R + 50, H - B); g.fillText(cmax.toPrecision(3), W - R + 50, T + 10);
    g.save(); g.translate(W - 8, T + (H - T - B) / 2 + 50); g.rotate(-Math.PI / 2); g.fillText(c.c_label, 0, 0); g.restore();
    charts.push({xy: true, canvas: cv});
  }
  try {
    var host = document.getElementById('charts');
    data.charts.forEach(function(c){
      var d = document.createElement('div'); d.className = 'chart'; host.appendChild(d);
      if (c.kind === 'xy') makeXY(d, c); else make(d, c);
    });
  } catch (e) { errors.push(String(e)); }
  function drawn(u){
    var cv = u.xy ? u.canvas : u.root.querySelector('canvas'); if (!cv) return false;
    var px = cv.getContext('2d').getImageData(0, 0, cv.width, cv.height).data, n = 0;
    for (var i = 0; i < px.length; i += 4) {
      // A series' colour (grid, axes and text are grey): some series was drawn.
      if (px[i+3] > 200 && Math.abs(px[i]-px[i+1]) + Math.abs(px[i+1]-px[i+2]) > 80) n++;
    }
    return n > 20;
  }
  function check(){
    var ok = 0, undrawn = [];
    charts.forEach(function(u, k){ if (drawn(u)) ok++; else undrawn.push(data.charts[k].kind); });
    var st = document.getElementById('selftest');
    st.setAttribute('data-charts', String(data.charts.length));
    st.setAttribute('data-made', String(charts.length));
    st.setAttribute('data-drawn', String(ok));
    st.setAttribute('data-errors', String(errors.length));
    // The largest |contour error| each contour chart plots (um), from the chart's own data.
    var peaks = {};
    charts.forEach(function(u, k){
      var c = data.charts[k]; if (c.kind !== 'contour') return;
      var m = 0; u.data[1].forEach(function(v){ if (Math.abs(v) > m) m = Math.abs(v); });
      peaks[c.run] = m;
    });
    st.setAttribute('data-peaks', JSON.stringify(peaks));
    st.setAttribute('data-undrawn', undrawn.join(' '));
    st.textContent = 'charts ' + ok + '/' + data.charts.length + ' drawn' + (errors.length ? '; errors: ' + errors.join(' | ') : '');
  }
  requestAnimationFrame(function(){ setTimeout(check, 100); });
})();
)";

/// Every run's own fields (those not in the tables), folded.
std::string run_parameters_html(const ReportInput& in) {
  if (!in.runs) return {};
  std::string h = "<h2>Parameters of every run</h2>\n";
  for (std::size_t i = 0; i < in.runs->runs.size(); ++i) {
    h += fmt::format("<details><summary>run {}</summary><table class=\"params\">", i + 1);
    for (const auto& [k, v] : in.runs->runs[i].raw->items()) {
      if (tabled(k)) continue;
      h += fmt::format("<tr><th>{}</th><td>{}</td></tr>", escape(k), escape(param_text(v)));
    }
    h += "</table></details>\n";
  }
  return h;
}

}  // namespace

std::string page_html(const ReportInput& in, const Rendered& r, const std::string& title) {
#ifdef ROTSYNC_HAVE_REPORT_ASSETS
  const std::string heading = title + ": " + r.kind_title;
  std::string h = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n";
  h += "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; "
       "script-src 'unsafe-inline'; style-src 'unsafe-inline'; img-src data:\">\n";
  h += fmt::format("<title>{}</title>\n<style>{}</style>\n<style>{}</style>\n</head><body>\n",
                   escape(heading), chart_asset("uPlot.min.css"), k_page_css);
  h += fmt::format(
      "<h1>{}</h1>\n<p class=\"note\">rotsync <span id=\"version\">{}</span> &middot; {} &middot; "
      "<span id=\"kind\">{}</span>{}{}. Drag on a chart to zoom, double-click to reset.</p>\n",
      escape(heading), k_version, escape(in.file.string()), escape(r.kind_title),
      r.note.empty() ? "" : " &middot; ", escape(r.note));
  h += "<h2>Summary</h2>\n" + r.summary_html;
  h += "<h2>Charts</h2>\n<div id=\"charts\"></div>\n<p id=\"selftest\" class=\"note\"></p>\n";
  h += run_parameters_html(in);
  if (!in.params.is_null()) {
    h += "<h2>Command parameters</h2>\n<details><summary>parameters.json</summary><pre "
         "id=\"parameters\">" +
         escape(detail::json_text(in.params, 2)) + "</pre></details>\n";
  }
  h += "<h2>Machine</h2>\n<pre id=\"machine\">" +
       escape(in.machine.is_null() ? std::string("(not recorded)")
                                   : detail::json_text(in.machine, 2)) +
       "</pre>\n";
  h += "<script type=\"application/json\" id=\"rotsync-data\">" +
       script_json(nlohmann::json{{"charts", r.charts}}) + "</script>\n<script>";
  h += chart_asset("uPlot.iife.min.js");
  h += "</script>\n<script>";
  h += k_page_js;
  h += "</script>\n</body></html>\n";
  return h;
#else
  (void)in, (void)r, (void)title;
  return {};
#endif
}

}  // namespace rotsync::report::detail
