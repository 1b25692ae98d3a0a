//! The animation: one self-contained HTML file (inline script and style, the motion
//! inlined as JSON; no network) that a browser plays — the sagittal and frontal views
//! side by side, every body its ellipsoid's projected outline, the spine, a time
//! slider (scrubbable), play/pause and speed. `animation.html#t=0.05` opens at
//! t = 0.05 s and stays there, so a headless browser's screenshot is deterministic.
//! The projections are computed here (the same as the stick figures'), the page only
//! draws ellipses.

use std::fmt::Write;

use super::kinematics::{Motion, projected_ellipse};
use super::palette;
use super::stick::View;

/// Four decimals of a millimetre are plenty for a picture.
fn num(v: f64) -> String {
    let s = format!("{v:.2}");
    if s == "-0.00" { "0.00".into() } else { s }
}

/// The motion as JSON: times (ms), body names and colours, and per view per frame the
/// ellipses `[cx, cy, rx, ry, angle]` (mm, rad) and the spine points (mm).
pub fn motion_json(motion: &Motion) -> String {
    let n = motion.bodies.len() - 1;
    let mut s = String::from("{\"t\":[");
    let times: Vec<String> = motion.frames.iter().map(|f| num(f.t * 1e3)).collect();
    s.push_str(&times.join(","));
    s.push_str("],\"bodies\":[");
    let bodies: Vec<String> = (motion.bodies.iter().enumerate())
        .map(|(b, body)| {
            format!(
                "{{\"name\":\"{}\",\"colour\":\"{}\"}}",
                body.name,
                palette::css(palette::body(b, n))
            )
        })
        .collect();
    s.push_str(&bodies.join(","));
    s.push_str("],\"views\":{");
    for (k, view) in [View::Sagittal, View::Frontal].into_iter().enumerate() {
        let _ = write!(s, "{}\"{}\":[", if k > 0 { "," } else { "" }, view.name().0);
        let frames: Vec<String> = (0..motion.frames.len())
            .map(|f| frame_json(motion, f, view))
            .collect();
        s.push_str(&frames.join(","));
        s.push(']');
    }
    s.push_str("}}");
    s
}

/// One frame of one view: `{"e": [[cx, cy, rx, ry, a], …], "s": [[x, y], …]}`.
fn frame_json(motion: &Motion, f: usize, view: View) -> String {
    let [u, v] = view.axes();
    let frame = &motion.frames[f];
    let ellipses: Vec<String> = (frame.poses.iter().zip(&motion.bodies))
        .map(|((r, a), body)| {
            let (r1, r2, ang) = projected_ellipse(body.semi, a, view.axes());
            let ang = if view == View::Frontal {
                std::f64::consts::PI - ang
            } else {
                ang
            };
            format!(
                "[{},{},{},{},{}]",
                num(view.across(r[u]) * 1e3),
                num(r[v] * 1e3),
                num(r1 * 1e3),
                num(r2 * 1e3),
                num(ang)
            )
        })
        .collect();
    let spine: Vec<String> = frame
        .chain
        .iter()
        .map(|p| format!("[{},{}]", num(view.across(p[u]) * 1e3), num(p[v] * 1e3)))
        .collect();
    format!(
        "{{\"e\":[{}],\"s\":[{}]}}",
        ellipses.join(","),
        spine.join(",")
    )
}

/// The page, `title` escaped by the caller.
pub fn page(title: &str, motion: &Motion) -> String {
    TEMPLATE
        .replace("__TITLE__", title)
        .replace("__DATA__", &motion_json(motion))
}

const TEMPLATE: &str = r#"<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>__TITLE__ — animation</title>
<style>
body{font-family:sans-serif;margin:12px;color:#222}
.views{display:flex;gap:12px;flex-wrap:wrap}
.view{border:1px solid #ccc}
.view h3{margin:4px 8px;font-size:14px;font-weight:normal}
#controls{margin:10px 0;display:flex;gap:10px;align-items:center}
#slider{width:520px}
#time{font-variant-numeric:tabular-nums;min-width:90px;display:inline-block}
.legend span{display:inline-block;margin-right:12px}
.legend i{display:inline-block;width:14px;height:10px;margin-right:4px;border:2px solid}
</style></head><body>
<h2>__TITLE__</h2>
<div id="controls"><button id="play">play</button>
<input id="slider" type="range" min="0" value="0" step="1"><span id="time"></span>
<label>speed <select id="speed"><option value="0.01">1/100</option><option value="0.05" selected>1/20</option><option value="0.2">1/5</option><option value="1">1</option></select></label></div>
<div class="legend" id="legend"></div>
<div class="views">
<div class="view"><h3>sagittal plane (X forward →, Z down ↓)</h3><canvas id="sagittal" width="560" height="520"></canvas></div>
<div class="view"><h3>frontal plane, seen from the front (Y: occupant's right ←, Z down ↓)</h3><canvas id="frontal" width="420" height="520"></canvas></div>
</div>
<p>Bodies are drawn as the orthographic outlines of their inertia ellipsoids; the black line is the linkage (hip, torso joints, N-T, N-H, head CG). Open as <code>animation.html#t=0.05</code> to show t = 0.05 s.</p>
<script>
const D = __DATA__;
const slider = document.getElementById('slider'), label = document.getElementById('time');
slider.max = D.t.length - 1;
const legend = document.getElementById('legend');
D.bodies.forEach(b => { const s = document.createElement('span'); s.innerHTML = '<i style="border-color:' + b.colour + '"></i>' + b.name; legend.appendChild(s); });
function bounds(view) {
  let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
  for (const f of D.views[view]) {
    for (const e of f.e) { const r = Math.max(e[2], e[3]); x0 = Math.min(x0, e[0] - r); x1 = Math.max(x1, e[0] + r); y0 = Math.min(y0, e[1] - r); y1 = Math.max(y1, e[1] + r); }
    for (const p of f.s) { x0 = Math.min(x0, p[0]); x1 = Math.max(x1, p[0]); y0 = Math.min(y0, p[1]); y1 = Math.max(y1, p[1]); }
  }
  return [x0, x1, y0, y1];
}
function draw(view, k) {
  const c = document.getElementById(view), g = c.getContext('2d');
  const [x0, x1, y0, y1] = bounds(view), m = 30;
  const s = Math.min((c.width - 2 * m) / (x1 - x0), (c.height - 2 * m) / (y1 - y0));
  const ox = (c.width - s * (x1 - x0)) / 2 - s * x0, oy = (c.height - s * (y1 - y0)) / 2 - s * y0;
  const X = x => ox + s * x, Y = y => oy + s * y;   // screen y grows downward, as Z does
  g.clearRect(0, 0, c.width, c.height);
  g.strokeStyle = '#eee'; g.lineWidth = 1;
  const step = 100;
  for (let x = Math.ceil(x0 / step) * step; x <= x1; x += step) { g.beginPath(); g.moveTo(X(x), Y(y0)); g.lineTo(X(x), Y(y1)); g.stroke(); }
  for (let y = Math.ceil(y0 / step) * step; y <= y1; y += step) { g.beginPath(); g.moveTo(X(x0), Y(y)); g.lineTo(X(x1), Y(y)); g.stroke(); }
  g.fillStyle = '#888'; g.font = '11px sans-serif'; g.fillText('grid 100 mm', 6, c.height - 6);
  const f = D.views[view][k];
  f.e.forEach((e, b) => {
    g.beginPath(); g.ellipse(X(e[0]), Y(e[1]), s * e[2], s * e[3], e[4], 0, 2 * Math.PI);
    g.fillStyle = D.bodies[b].colour + '40'; g.fill();
    g.strokeStyle = D.bodies[b].colour; g.lineWidth = 2; g.stroke();
  });
  g.strokeStyle = '#222'; g.lineWidth = 2; g.beginPath();
  f.s.forEach((p, i) => i ? g.lineTo(X(p[0]), Y(p[1])) : g.moveTo(X(p[0]), Y(p[1]))); g.stroke();
  g.fillStyle = '#222'; f.s.forEach(p => { g.beginPath(); g.arc(X(p[0]), Y(p[1]), 3, 0, 2 * Math.PI); g.fill(); });
}
function show(k) {
  k = Math.max(0, Math.min(D.t.length - 1, k)); slider.value = k;
  label.textContent = 't = ' + D.t[k].toFixed(1) + ' ms';
  draw('sagittal', k); draw('frontal', k);
}
function nearest(ms) { let best = 0; D.t.forEach((t, i) => { if (Math.abs(t - ms) < Math.abs(D.t[best] - ms)) best = i; }); return best; }
function fromHash() { const m = /t=([0-9.eE+-]+)/.exec(location.hash); show(m ? nearest(parseFloat(m[1]) * 1e3) : +slider.value); }
let playing = false, last = 0, simulated = 0;
const button = document.getElementById('play');
function tick(now) {
  if (!playing) return;
  simulated += (now - last) * parseFloat(document.getElementById('speed').value); last = now;
  let k = nearest(D.t[0] + simulated);
  if (D.t[0] + simulated > D.t[D.t.length - 1]) { simulated = 0; k = 0; }
  show(k); requestAnimationFrame(tick);
}
button.onclick = () => { playing = !playing; button.textContent = playing ? 'pause' : 'play';
  if (playing) { simulated = D.t[+slider.value] - D.t[0]; last = performance.now(); requestAnimationFrame(tick); } };
slider.oninput = () => { playing = false; button.textContent = 'play'; show(+slider.value); };
window.addEventListener('hashchange', fromHash);
fromHash();
</script></body></html>
"#;
