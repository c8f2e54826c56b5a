//! The plots page: one self-contained HTML file with inline SVG (speed
//! over time before and after, distance over time against the ease, the
//! path in the plane of its two widest axes) and a little inline script
//! (hover readouts, a filter by node or animation name). No network, no
//! external font: it opens from `file://` and works offline.
//!
//! Every series is decimated to the plot's width in pixels before it is
//! written (a speed series keeps the slowest and fastest value of each
//! pixel column, so no spike is lost; a path keeps one point per pixel it
//! moves), so a channel costs a few tens of kB however many keys it has.
//! Colours are the Okabe–Ito palette, which survives the common colour
//! blindnesses, and each series also has its own line style.

mod svg;

use crate::ease::Ease;
use crate::track::Track;
use std::fmt::Write as _;

/// One channel's panel.
#[derive(Debug, Clone, Default)]
pub(crate) struct Panel<'a> {
    /// `animations[a].channels[c]`.
    pub place: String,
    /// The node's name (or index) and the animation's, for the filter.
    pub node: String,
    pub animation: String,
    /// `retimed`, `left`, `warped`, or `profile` for a file plotted on
    /// its own.
    pub status: String,
    /// Why it was left.
    pub reason: Option<String>,
    /// The measures shown, (report key, label, value).
    pub measures: Vec<(&'static str, &'static str, Option<f64>)>,
    /// Keys in and out.
    pub keys: (usize, usize),
    /// Notes and missed targets.
    pub notes: Vec<String>,
    /// The translation before and after.
    pub before: Option<&'a Track>,
    pub after: Option<&'a Track>,
    /// The ease the distance is drawn against (`None`: constant speed).
    pub ease: Option<&'a Ease>,
    /// Pixels a plotted column spans: 1 (screen resolution), more for
    /// files of many channels, so a page stays a few MB.
    pub column: f64,
}

/// What the summary needs of a panel, kept once its plots are rendered
/// (the tracks are not).
#[derive(Debug, Clone, Default)]
pub(crate) struct Meta {
    pub status: String,
    pub reason: Option<String>,
    pub measures: Vec<(&'static str, &'static str, Option<f64>)>,
}

/// One file's part of the page: its panels rendered.
#[derive(Debug, Clone, Default)]
pub(crate) struct Section {
    /// The file (input → output).
    pub title: String,
    pub panels: Vec<(Meta, String)>,
    pub warnings: Vec<String>,
}

impl Section {
    /// Renders `panel` into the section (its tracks can go).
    pub(crate) fn add(&mut self, panel: &Panel<'_>) {
        let meta = Meta {
            status: panel.status.clone(),
            reason: panel.reason.clone(),
            measures: panel.measures.clone(),
        };
        self.panels.push((meta, render(panel)));
    }
}

/// The column width of a file of `channels` channels: screen resolution
/// up to 40 channels (about 90 kB of page each), coarser beyond, so a
/// file's plots stay under about 4 MB.
pub(crate) fn column_for(channels: usize) -> f64 {
    channels.div_ceil(40).max(1) as f64
}

/// Escapes text for HTML.
pub(crate) fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A measure as the page shows it (the report's value is in `data-value`).
fn shown(v: Option<f64>) -> String {
    v.map_or("–".into(), |v| format!("{v:.2e}"))
}

/// The summary's first line: files, channels re-timed, left by reason,
/// moved with an ancestor, plotted and compared.
fn counts(files: usize, panels: &[&Meta]) -> String {
    let count = |st: &str| panels.iter().filter(|p| p.status == st).count();
    let mut reasons: std::collections::BTreeMap<&str, usize> = Default::default();
    for p in panels.iter().filter(|p| p.status == "left") {
        *reasons
            .entry(p.reason.as_deref().unwrap_or("?"))
            .or_default() += 1;
    }
    let mut out = String::new();
    let _ = write!(
        out,
        "<p><span data-count=\"files\">{files}</span> file(s), \
         <span data-count=\"retimed\">{}</span> channel(s) re-timed, \
         <span data-count=\"left\">{}</span> left",
        count("retimed"),
        count("left")
    );
    if !reasons.is_empty() {
        let r: Vec<String> = reasons
            .iter()
            .map(|(k, n)| format!("{} {n}", esc(k)))
            .collect();
        let _ = write!(out, " ({})", r.join(", "));
    }
    let warped = count("warped");
    if warped > 0 {
        let _ = write!(out, ", {warped} moved with an ancestor");
    }
    for (st, what) in [("profile", "plotted"), ("compared", "compared")] {
        let n = count(st);
        if n > 0 {
            let _ = write!(out, ", <span data-count=\"{st}\">{n}</span> {what}");
        }
    }
    out.push_str(".</p>");
    out
}

/// The table of the worst of each measure over the channels measured
/// (all but those left).
fn worst(panels: &[&Meta]) -> String {
    let mut out = String::from("<table class=\"worst\"><tr><th>measure</th>");
    let keys: Vec<(&str, &str)> = panels
        .iter()
        .flat_map(|p| p.measures.iter().map(|m| (m.0, m.1)))
        .fold(Vec::new(), |mut v, k| {
            if !v.contains(&k) {
                v.push(k);
            }
            v
        });
    for (_, label) in &keys {
        let _ = write!(out, "<th>{}</th>", esc(label));
    }
    let measured = panels.iter().filter(|p| p.status != "left").count();
    let _ = write!(
        out,
        "</tr><tr><th>worst over the {measured} channel{} measured</th>",
        if measured == 1 { "" } else { "s" }
    );
    for (key, _) in &keys {
        let worst = panels
            .iter()
            .filter(|p| p.status != "left")
            .filter_map(|p| p.measures.iter().find(|m| m.0 == *key).and_then(|m| m.2))
            .reduce(f64::max);
        let _ = write!(out, "<td data-worst=\"{key}\">{}</td>", shown(worst));
    }
    out.push_str("</tr></table>");
    out
}

/// The summary at the top: files, channels re-timed and left by reason,
/// the worst of each measure over the re-timed channels, the warnings.
fn summary(sections: &[Section]) -> String {
    let panels: Vec<&Meta> = sections
        .iter()
        .flat_map(|s| s.panels.iter().map(|p| &p.0))
        .collect();
    let mut out = String::from("<section id=\"summary\"><h2>Summary</h2>");
    out.push_str(&counts(sections.len(), &panels));
    out.push_str(&worst(&panels));
    for s in sections {
        for w in &s.warnings {
            let _ = write!(
                out,
                "<p class=\"warning\">{}: {}</p>",
                esc(&s.title),
                esc(w)
            );
        }
    }
    out.push_str("</section>");
    out
}

/// A channel's heading: place, node, animation, status and reason.
fn heading(p: &Panel<'_>) -> String {
    format!(
        "{} <span class=\"node\">{}</span> <span class=\"anim\">{}</span> <span class=\"status\" data-status=\"{}\">{}{}</span>",
        esc(&p.place),
        esc(&p.node),
        esc(&p.animation),
        esc(&p.status),
        esc(&p.status),
        p.reason
            .as_ref()
            .map_or(String::new(), |r| format!(" ({})", esc(r)))
    )
}

/// A channel's table of keys and measures, then its notes.
fn measures(p: &Panel<'_>) -> String {
    let mut out = String::from("<table class=\"measures\"><tr><th>keys</th>");
    for (_, label, _) in &p.measures {
        let _ = write!(out, "<th>{}</th>", esc(label));
    }
    let _ = write!(
        out,
        "</tr><tr><td data-keys-in=\"{}\" data-keys-out=\"{}\">{} → {}</td>",
        p.keys.0, p.keys.1, p.keys.0, p.keys.1
    );
    for (key, _, v) in &p.measures {
        let value = v.map_or("null".into(), |v| format!("{v:?}"));
        let _ = write!(
            out,
            "<td data-measure=\"{key}\" data-value=\"{value}\">{}</td>",
            shown(*v)
        );
    }
    out.push_str("</tr></table>");
    if !p.notes.is_empty() {
        out.push_str("<ul class=\"notes\">");
        for n in &p.notes {
            let _ = write!(out, "<li>{}</li>", esc(n));
        }
        out.push_str("</ul>");
    }
    out
}

/// One channel's section: its measures and notes, then its plots (or,
/// for a channel left, a collapsed line with the reason).
fn render(p: &Panel<'_>) -> String {
    let mut out = String::new();
    let _ = write!(
        out,
        "<section class=\"channel {}\" data-place=\"{}\" data-node=\"{}\" data-animation=\"{}\">",
        esc(&p.status),
        esc(&p.place),
        esc(&p.node),
        esc(&p.animation)
    );
    let plotted = p.before.is_some() || p.after.is_some();
    let collapsed = p.status == "left" || !plotted;
    if collapsed {
        let _ = write!(out, "<details><summary>{}</summary>", heading(p));
    } else {
        let _ = write!(out, "<h3>{}</h3>", heading(p));
    }
    out.push_str(&measures(p));
    if plotted {
        out.push_str("<div class=\"plots\">");
        let k = p.column.max(1.0);
        out.push_str(&svg::speed(p.before, p.after, false, k));
        out.push_str(&svg::speed(p.before, p.after, true, k));
        out.push_str(&svg::distance((p.before, p.after), p.ease, k));
        out.push_str(&svg::path(p.before, p.after, k));
        out.push_str("</div>");
    }
    if collapsed {
        out.push_str("</details>");
    }
    out.push_str("</section>");
    out
}

/// The whole page.
pub(crate) fn page(title: &str, sections: &[Section]) -> String {
    let mut out = String::with_capacity(64 * 1024);
    let _ = write!(
        out,
        "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\">\
         <meta name=\"viewport\" content=\"width=device-width\"><title>{}</title><style>{STYLE}</style></head><body>",
        esc(title)
    );
    let _ = write!(
        out,
        "<header><h1>{}</h1><label>Filter by node or animation: <input id=\"filter\" type=\"search\" placeholder=\"name\"></label> \
         <span id=\"shown\"></span></header>",
        esc(title)
    );
    out.push_str(&summary(sections));
    out.push_str(LEGEND);
    for s in sections {
        let _ = write!(out, "<section class=\"file\"><h2>{}</h2>", esc(&s.title));
        for (_, html) in &s.panels {
            out.push_str(html);
        }
        out.push_str("</section>");
    }
    let _ = write!(
        out,
        "<div id=\"tip\" hidden></div><script>{SCRIPT}</script></body></html>"
    );
    out
}

/// Colours (Okabe–Ito) and line styles, explained once.
const LEGEND: &str = "<p class=\"legend\"><svg width=\"40\" height=\"10\"><line x1=\"0\" y1=\"5\" x2=\"40\" y2=\"5\" class=\"before\"/></svg> before (input) \
<svg width=\"40\" height=\"10\"><line x1=\"0\" y1=\"5\" x2=\"40\" y2=\"5\" class=\"after\"/></svg> after (output) \
<svg width=\"40\" height=\"10\"><line x1=\"0\" y1=\"5\" x2=\"40\" y2=\"5\" class=\"ease\"/></svg> requested ease \
<svg width=\"12\" height=\"12\"><circle cx=\"6\" cy=\"6\" r=\"4\" class=\"key-in\"/></svg> input key \
<svg width=\"12\" height=\"12\"><circle cx=\"6\" cy=\"6\" r=\"2\" class=\"key-out\"/></svg> output key \
<svg width=\"12\" height=\"12\"><rect x=\"2\" y=\"2\" width=\"8\" height=\"8\" class=\"hold\"/></svg> hold \
<svg width=\"12\" height=\"12\"><path d=\"M6 1 L11 11 L1 11 Z\" class=\"turn\"/></svg> corner or apex (turn over 20°)</p>";

const STYLE: &str = "body{font:14px/1.4 system-ui,-apple-system,'Segoe UI',Roboto,sans-serif;margin:0 auto;max-width:1240px;padding:0 16px;color:#222}\
header{position:sticky;top:0;background:#fff;padding:8px 0;border-bottom:1px solid #ccc;z-index:2}\
h1{font-size:20px;margin:4px 0}h2{font-size:17px;margin:18px 0 6px}h3{font-size:15px;margin:14px 0 4px}\
table{border-collapse:collapse;margin:4px 0}th,td{border:1px solid #ddd;padding:2px 8px;text-align:right}th{background:#f4f4f4;font-weight:600}\
.node{font-weight:600}.anim{color:#555}.status{color:#555}.warning{color:#a40}\
.plots{display:grid;grid-template-columns:1fr 1fr;gap:8px}.plots svg{width:100%;height:auto;background:#fff;border:1px solid #ddd}\
.plots svg.wide{grid-column:1/3}\
.axis{stroke:#444;stroke-width:1;fill:none}.grid{stroke:#eee;stroke-width:1}\
.before{stroke:#E69F00;stroke-width:1.5;fill:none;stroke-dasharray:6 3}.after{stroke:#0072B2;stroke-width:1.5;fill:none}\
.ease{stroke:#009E73;stroke-width:1.5;fill:none;stroke-dasharray:2 3}\
.key-in{fill:none;stroke:#D55E00;stroke-width:1.5}.key-out{fill:#0072B2}.hold{fill:#CC79A7}.turn{fill:#000}\
text{font-size:11px;fill:#333}.label{font-size:12px;fill:#111}\
#tip{position:fixed;pointer-events:none;background:#fffbe6;border:1px solid #aaa;padding:3px 6px;font-size:12px;z-index:3}\
details summary{cursor:pointer}.legend svg{vertical-align:middle}";

/// Hover readouts and the filter.
const SCRIPT: &str = r#"
(function(){
const tip=document.getElementById('tip');
function pts(el){return el.getAttribute('points').trim().split(/\s+/).map(p=>p.split(',').map(Number));}
function fmt(v){return Math.abs(v)>=1e4||Math.abs(v)<1e-2&&v!==0?v.toExponential(3):v.toFixed(3);}
document.querySelectorAll('svg.chart').forEach(svg=>{
  const d=svg.dataset,left=+d.left,top=+d.top,w=+d.w,h=+d.h,x0=+d.x0,x1=+d.x1,y0=+d.y0,y1=+d.y1;
  svg.addEventListener('mousemove',ev=>{
    const r=svg.getBoundingClientRect(),vb=svg.viewBox.baseVal;
    const px=(ev.clientX-r.left)*vb.width/r.width,py=(ev.clientY-r.top)*vb.height/r.height;
    if(px<left||px>left+w||py<top||py>top+h){tip.hidden=true;return;}
    const x=x0+(px-left)/w*(x1-x0);
    let lines=[d.xname+' '+fmt(x)+' '+d.xunit];
    svg.querySelectorAll('polyline[data-name]').forEach(pl=>{
      const p=pts(pl);let best=null;
      for(const q of p){if(best===null||Math.abs(q[0]-px)<Math.abs(best[0]-px))best=q;}
      if(best){const y=y0+(top+h-best[1])/h*(y1-y0);lines.push(pl.dataset.name+' '+fmt(y)+' '+d.yunit);}
    });
    tip.textContent=lines.join(' · ');tip.hidden=false;
    tip.style.left=(ev.clientX+12)+'px';tip.style.top=(ev.clientY+12)+'px';
  });
  svg.addEventListener('mouseleave',()=>{tip.hidden=true;});
});
const input=document.getElementById('filter'),shown=document.getElementById('shown');
function apply(){
  const q=input.value.trim().toLowerCase();let n=0,all=0;
  document.querySelectorAll('section.channel').forEach(s=>{
    all++;const hit=!q||s.dataset.node.toLowerCase().includes(q)||s.dataset.animation.toLowerCase().includes(q);
    s.hidden=!hit;if(hit)n++;
  });
  shown.textContent=n+' of '+all+' channels shown';
}
input.addEventListener('input',apply);apply();
})();
"#;
