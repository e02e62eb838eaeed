//! An animation of a jump as one self-contained HTML page: the robot as a stick figure, the torso
//! height over time, a scrubber, play/pause and a playback speed.
//!
//! [`animation_html`] writes a single file that needs nothing else: no network, no external
//! scripts, styles or fonts (a Content-Security-Policy forbids loading anything). The frames are
//! embedded as JSON in `<script type="application/json" id="data">`, escaped so that text such as
//! `</script>` in a title cannot end the element.
//!
//! The page shows
//! * `<canvas id="robot">`: every link as a thick rounded line (one colour per link, named in the
//!   legend), joints as dots, feet as rings (filled while within a few mm of the ground), the
//!   ground line at z = 0 with hatching, a scale bar, and the time, frame and phase in the top left
//!   corner. The world scale is fixed from the bounding box of all frames (equal aspect ratio), so
//!   the view does not jump;
//! * `<canvas id="trace">`: torso height over time on the phase bands, the standing height as a
//!   dashed line, the events as vertical markers, and a cursor at the current time (click or drag
//!   on it to seek);
//! * `<input type="range" id="scrubber">` over frame indices, `<button id="play">`,
//!   `<select id="speed">` (0.1×, 0.25×, 1× real time; default 1×) and `<span id="readout">` with
//!   time (ms), torso height (m) and phase. Keyboard: space plays/pauses, the arrow keys step one
//!   frame, Home/End jump to the first/last frame.
//!
//! The page is `assets/animation.html` with its slots filled: the style sheet
//! `assets/animation.css`, the scripts `assets/animation-errors.js` (runs first, collects errors)
//! and `assets/animation.js`, all inline, and the title and data from the [`Animation`]. The
//! scripts are checked with `node --check` (`tests/javascript.rs`) and run in headless Chromium
//! (the browser test below).
//!
//! Hooks for tests:
//! * `window.pamkitAnimation = { frameCount, currentFrame(), setFrame(i), drawnSegments() }`;
//! * on `<body>`: `data-ready="1"` after the first draw; after every draw of the robot
//!   `data-frame` (index), `data-segments` (segments drawn) and `data-checksum` (a hash of the drawn
//!   geometry in canvas pixels); `data-errors` collects script errors, failed loads, CSP
//!   violations and `console.error` calls (empty when all is well); `data-playing` is `1` or `0`;
//! * the URL hash, read at start-up, parameters joined by `&`:
//!   `#frame=K` shows frame K (`last` for the last one) through `pamkitAnimation.setFrame`,
//!   `#speed=0.25` selects a speed, and, after the `load` event, `#scrub=K` sets the scrubber's
//!   value to K and dispatches an `input` event on it (the real handler), `#keys=ArrowRight,Space`
//!   dispatches those `keydown` events on the body (`Space` for the space bar). When the hash is
//!   not empty, `data-pixels` (sum of all bytes of the robot canvas) and `data-hooks="done"` are
//!   set once these have run.

use serde_json::{Value, json};

/// One frame of an [`Animation`].
#[derive(Clone, Debug, PartialEq)]
pub struct AnimationFrame {
    /// Simulation time (s).
    pub time: f64,
    /// Every link as a segment `[(x0, z0), (x1, z1)]` in the x–z plane (m), z up; in the order of
    /// [`Animation::link_names`]. Segments with a non-finite coordinate are not drawn.
    pub segments: Vec<[(f64, f64); 2]>,
    /// Torso height (m), the quantity of the height trace.
    pub torso_height: f64,
    /// Contact phase: `"double_support"`, `"left_support"`, `"right_support"` or `"flight"` (other
    /// text is shown as is, in grey).
    pub phase: String,
}

/// A recorded motion to be shown by [`animation_html`].
#[derive(Clone, Debug, PartialEq)]
pub struct Animation {
    /// Page title and heading.
    pub title: String,
    /// Names of the links, one per segment of a frame (legend and colours).
    pub link_names: Vec<String>,
    /// The frames, by increasing time.
    pub frames: Vec<AnimationFrame>,
    /// Events as `(time in s, label)`, e.g. `(0.183, "liftoff")`; vertical markers on the trace.
    pub events: Vec<(f64, String)>,
    /// Torso height when standing (m), a dashed reference line on the height trace.
    pub standing_height: f64,
}

/// The animation as one self-contained HTML page (see the module documentation).
pub fn animation_html(a: &Animation) -> String {
    let title = html_escape(&a.title);
    let data = script_json(&animation_json(a));
    let capacity = PAGE.len() + STYLE.len() + ERROR_HOOKS.len() + SCRIPT.len() + 2 * title.len() + data.len();
    let slot = |name: &str| match name {
        "title" => Some(title.as_str()),
        "style" => Some(STYLE),
        "error_hooks" => Some(ERROR_HOOKS),
        "data" => Some(data.as_str()),
        "script" => Some(SCRIPT),
        _ => None,
    };
    fill_slots(PAGE, slot, capacity)
}

/// `x` rounded to `1/scale` as a JSON number; `null` when not finite.
fn rounded(x: f64, scale: f64) -> Value {
    if !x.is_finite() {
        Value::Null
    } else if x.abs() * scale < 1e15 {
        json!((x * scale).round() / scale)
    } else {
        json!(x)
    }
}

/// The data of the page: columns of time, torso height and phase, and per frame the segment
/// endpoints flattened to `[x0, z0, x1, z1, ...]` (positions to 10 µm, times to 1 µs).
fn animation_json(a: &Animation) -> Value {
    let (pos, time) = (1e5, 1e6);
    let seg: Vec<Value> = a
        .frames
        .iter()
        .map(|f| {
            let flat: Vec<Value> = f
                .segments
                .iter()
                .flat_map(|[(x0, z0), (x1, z1)]| [*x0, *z0, *x1, *z1])
                .map(|v| rounded(v, pos))
                .collect();
            Value::Array(flat)
        })
        .collect();
    json!({
        "title": a.title,
        "links": a.link_names,
        "standing": rounded(a.standing_height, pos),
        "t": a.frames.iter().map(|f| rounded(f.time, time)).collect::<Vec<_>>(),
        "h": a.frames.iter().map(|f| rounded(f.torso_height, pos)).collect::<Vec<_>>(),
        "phase": a.frames.iter().map(|f| f.phase.as_str()).collect::<Vec<_>>(),
        "seg": seg,
        "events": a.events.iter().map(|(t, label)| json!([rounded(*t, time), label])).collect::<Vec<_>>(),
    })
}

/// JSON text that is safe inside a `<script>` element: `<`, `>` and `&` (which JSON has only
/// inside strings) become `\u` escapes, as do U+2028/U+2029.
fn script_json(v: &Value) -> String {
    let s = v.to_string();
    let mut o = String::with_capacity(s.len() + 16);
    for c in s.chars() {
        match c {
            '<' => o.push_str("\\u003c"),
            '>' => o.push_str("\\u003e"),
            '&' => o.push_str("\\u0026"),
            '\u{2028}' => o.push_str("\\u2028"),
            '\u{2029}' => o.push_str("\\u2029"),
            c => o.push(c),
        }
    }
    o
}

/// Text for HTML element content (the title): the SVG writer's XML escaping (`&apos;` is
/// valid HTML5 too); line breaks become spaces.
fn html_escape(s: &str) -> String {
    crate::svg::esc(s)
}

/// The page skeleton. [`animation_html`] fills its slots: `{{title}}` (twice), `{{style}}`,
/// `{{error_hooks}}`, `{{data}}` and `{{script}}`. The assets end with a newline, which ends the
/// line of their slot.
const PAGE: &str = include_str!("../assets/animation.html");

/// The style sheet, inline in `<style>` (the page's CSP allows no other).
const STYLE: &str = include_str!("../assets/animation.css");

/// The first script of the page: records script errors, failed loads, CSP violations and
/// `console.error` calls in `data-errors` on `<body>`.
const ERROR_HOOKS: &str = include_str!("../assets/animation-errors.js");

/// The page's script: reads the data element, draws the robot and the height trace, and wires the
/// controls and the hooks for tests.
const SCRIPT: &str = include_str!("../assets/animation.js");

/// `template` with every `{{name}}` for which `value(name)` is `Some` replaced by that value, in
/// one pass (inserted text is not searched again); other braces are kept as they are.
fn fill_slots<'a>(template: &str, value: impl Fn(&str) -> Option<&'a str>, capacity: usize) -> String {
    let mut out = String::with_capacity(capacity);
    let mut rest = template;
    while let Some(open) = rest.find("{{") {
        let after = &rest[open + 2..];
        let slot = after
            .find("}}")
            .and_then(|close| Some((close, value(&after[..close])?)));
        match slot {
            Some((close, v)) => {
                out.push_str(&rest[..open]);
                out.push_str(v);
                rest = &after[close + 2..];
            }
            None => {
                out.push_str(&rest[..open + 2]);
                rest = after;
            }
        }
    }
    out.push_str(rest);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A planar two-legged robot crouching, jumping and landing (torso, two thighs, two shanks, two
    /// feet), with the phases and events that go with it.
    pub(super) fn jump_animation(title: &str) -> Animation {
        let (thigh, shank, torso, foot) = (0.2, 0.2, 0.3, 0.07);
        let names = [
            "torso",
            "left thigh",
            "left shank",
            "left foot",
            "right thigh",
            "right shank",
            "right foot",
        ];
        // Knee placed forward of the hip-ankle line (two-link inverse kinematics).
        let knee = |hip: (f64, f64), ankle: (f64, f64)| {
            let (dx, dz) = (ankle.0 - hip.0, ankle.1 - hip.1);
            let d = (dx * dx + dz * dz).sqrt().min(thigh + shank - 1e-9);
            let a = (thigh * thigh - shank * shank + d * d) / (2.0 * d);
            let hgt = (thigh * thigh - a * a).max(0.0).sqrt();
            let (ux, uz) = (dx / d, dz / d);
            (hip.0 + a * ux - hgt * uz, hip.1 + a * uz + hgt * ux)
        };
        let n = 60;
        let (t_push, t_lift, t_land, t_settle, t_end) = (0.08, 0.18, 0.44, 0.46, 0.58);
        let (vx, g) = (0.8, 9.81);
        let smooth = |s: f64| s * s * (3.0 - 2.0 * s);
        let hip_at = |t: f64| -> (f64, f64) {
            if t < t_push {
                (0.02 + 0.04 * (t / t_lift).powi(2), 0.36 - 0.08 * (t / t_push).powi(2))
            } else if t < t_lift {
                let s = (t - t_push) / (t_lift - t_push);
                (0.02 + 0.04 * (t / t_lift).powi(2), 0.28 + 0.115 * smooth(s))
            } else if t < t_land {
                let tau = t - t_lift;
                let vz = g * (t_land - t_lift) / 2.0;
                (0.06 + vx * tau, 0.395 + vz * tau - 0.5 * g * tau * tau)
            } else {
                let x_land = 0.06 + vx * (t_land - t_lift);
                let tau = t - t_land;
                let z = if t < t_settle {
                    0.395 - 0.6 * tau
                } else {
                    0.383 - 0.06 * ((t - t_settle) / (t_end - t_settle) * std::f64::consts::PI).sin()
                };
                (x_land + 0.04 * (1.0 - (-tau / 0.03).exp()), z)
            }
        };
        // Ankles: planted until liftoff, swung forward in flight, the right one lands first.
        let lift_hip = hip_at(t_lift);
        let land_hip = hip_at(t_land);
        let ankle_at = |t: f64, sgn: f64| -> (f64, f64) {
            let x_stance = 0.02 + 0.015 * sgn;
            let rel_lift = (x_stance - lift_hip.0, -lift_hip.1);
            let right = sgn > 0.0;
            let rel_land = (0.035 + 0.015 * sgn, -land_hip.1 + if right { 0.0 } else { 0.02 });
            let hip = hip_at(t);
            if t < t_lift {
                (x_stance, 0.0)
            } else if t < t_land {
                let u = (t - t_lift) / (t_land - t_lift);
                let s = smooth(u);
                let tuck = 0.09 * (std::f64::consts::PI * u).sin();
                let rel = (
                    rel_lift.0 + s * (rel_land.0 - rel_lift.0),
                    rel_lift.1 + s * (rel_land.1 - rel_lift.1) + tuck,
                );
                (hip.0 + rel.0, hip.1 + rel.1)
            } else if right {
                (land_hip.0 + rel_land.0, 0.0)
            } else if t < t_settle {
                (hip.0 + rel_land.0, 0.02 * (t_settle - t) / (t_settle - t_land))
            } else {
                (hip_at(t_settle).0 + rel_land.0, 0.0)
            }
        };
        let mut frames = Vec::new();
        let mut apex = (0.0, 0.0);
        for i in 0..n {
            let t = t_end * i as f64 / (n - 1) as f64;
            let hip = hip_at(t);
            let phase = if t < t_lift {
                "double_support"
            } else if t < t_land {
                "flight"
            } else if t < t_settle {
                "right_support"
            } else {
                "double_support"
            };
            if hip.1 > apex.1 {
                apex = (t, hip.1);
            }
            let mut segments = vec![[hip, (hip.0 + 0.04, hip.1 + torso)]];
            for sgn in [-1.0, 1.0] {
                let ankle = ankle_at(t, sgn);
                let k = knee(hip, ankle);
                segments.push([hip, k]);
                segments.push([k, ankle]);
                segments.push([ankle, (ankle.0 + foot, ankle.1)]);
            }
            frames.push(AnimationFrame {
                time: t,
                segments,
                torso_height: hip.1 + torso / 2.0,
                phase: phase.to_string(),
            });
        }
        Animation {
            title: title.to_string(),
            link_names: names.iter().map(|s| s.to_string()).collect(),
            frames,
            events: vec![
                (t_push, "push-off".to_string()),
                (t_lift, "liftoff".to_string()),
                (apex.0, "apex".to_string()),
                (t_land, "touchdown".to_string()),
            ],
            standing_height: 0.36 + torso / 2.0,
        }
    }

    /// The text of the `<script type="application/json" id="data">` element.
    pub(super) fn data_text(html: &str) -> &str {
        let open = "<script type=\"application/json\" id=\"data\">";
        let start = html.find(open).expect("data element") + open.len();
        let len = html[start..].find("</script>").expect("end of data element");
        &html[start..start + len]
    }

    #[test]
    fn page_is_self_contained_and_has_the_controls() {
        let html = animation_html(&jump_animation("Jump"));
        for id in [
            "id=\"robot\"",
            "id=\"trace\"",
            "type=\"range\" id=\"scrubber\"",
            "id=\"play\"",
            "id=\"speed\"",
            "id=\"readout\"",
        ] {
            assert!(html.contains(id), "missing {id}");
        }
        for v in ["\"0.1\"", "\"0.25\"", "\"1\" selected"] {
            assert!(html.contains(&format!("<option value={v}")), "speed option {v}");
        }
        for bad in ["http://", "https://", "src=", "@import", "url("] {
            assert!(!html.contains(bad), "page refers to something outside: {bad}");
        }
        assert!(html.contains("<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none';"));
        assert_eq!(html.matches("<script").count(), 3);
        assert_eq!(html.matches("</script>").count(), 3);
    }

    #[test]
    fn data_round_trips_and_is_rounded() {
        let a = jump_animation("Jump");
        let html = animation_html(&a);
        let v: Value = serde_json::from_str(data_text(&html)).unwrap();
        assert_eq!(v["t"].as_array().unwrap().len(), a.frames.len());
        assert_eq!(v["seg"][5].as_array().unwrap().len(), 4 * a.link_names.len());
        assert_eq!(v["links"][1], "left thigh");
        assert_eq!(v["phase"][0], "double_support");
        assert_eq!(v["events"][1][1], "liftoff");
        assert_eq!(v["standing"], json!(0.51));
        let x = v["seg"][7][2].as_f64().unwrap();
        assert_eq!((x * 1e5).round() / 1e5, x);
        assert!((x - a.frames[7].segments[0][1].0).abs() <= 5e-6);
    }

    #[test]
    fn script_breaking_text_is_escaped() {
        let mut a = jump_animation("Jump </script><script>alert(1)</script> & <!-- \u{2028} \"q\" 'a'");
        a.link_names[0] = "</SCRIPT> torso".to_string();
        a.events.push((0.1, "<b>".to_string()));
        a.frames[3].phase = "</script>".to_string();
        let html = animation_html(&a);
        assert_eq!(html.to_ascii_lowercase().matches("</script>").count(), 3);
        assert!(!html.contains("<!--"));
        assert!(html.contains("<title>Jump &lt;/script&gt;&lt;script&gt;alert(1)&lt;/script&gt; &amp; &lt;!-- "));
        let v: Value = serde_json::from_str(data_text(&html)).unwrap();
        assert_eq!(v["title"].as_str().unwrap(), a.title);
        assert_eq!(v["links"][0], "</SCRIPT> torso");
        assert_eq!(v["phase"][3], "</script>");
    }

    #[test]
    fn non_finite_values_become_null() {
        let mut a = jump_animation("Jump");
        a.frames[2].segments[1][0].0 = f64::NAN;
        a.frames[2].torso_height = f64::INFINITY;
        a.standing_height = f64::NAN;
        let html = animation_html(&a);
        let v: Value = serde_json::from_str(data_text(&html)).unwrap();
        assert!(v["seg"][2][4].is_null());
        assert!(v["h"][2].is_null());
        assert!(v["standing"].is_null());
    }

    #[test]
    fn empty_animation_still_makes_a_page() {
        let a = Animation {
            title: String::new(),
            link_names: Vec::new(),
            frames: Vec::new(),
            events: Vec::new(),
            standing_height: 0.5,
        };
        let html = animation_html(&a);
        let v: Value = serde_json::from_str(data_text(&html)).unwrap();
        assert_eq!(v["t"], json!([]));
    }

    #[test]
    fn template_has_exactly_the_known_slots() {
        let mut slots = Vec::new();
        let mut rest = PAGE;
        while let Some(open) = rest.find("{{") {
            let close = rest[open..].find("}}").expect("unclosed slot") + open;
            slots.push(&rest[open + 2..close]);
            rest = &rest[close + 2..];
        }
        assert_eq!(slots, ["title", "style", "error_hooks", "title", "data", "script"]);
        assert_eq!(PAGE.matches("{{").count(), slots.len());
        assert_eq!(PAGE.matches("}}").count(), slots.len());
    }

    #[test]
    fn slots_are_filled_in_one_pass() {
        let value = |name: &str| match name {
            "a" => Some("{{b}}"),
            "b" => Some("B"),
            _ => None,
        };
        assert_eq!(fill_slots("x{{a}}y{{b}}{{c}}{{", value, 0), "x{{b}}yB{{c}}{{");
        let html = animation_html(&jump_animation("{{data}} {{script}}"));
        assert!(html.contains("<title>{{data}} {{script}}</title>"));
        assert_eq!(html.matches("'use strict';").count(), 2);
    }

    #[test]
    fn assets_cannot_end_their_inline_element() {
        for (name, asset, end) in [
            ("animation.css", STYLE, "</style"),
            ("animation-errors.js", ERROR_HOOKS, "</script"),
            ("animation.js", SCRIPT, "</script"),
        ] {
            assert!(!asset.to_ascii_lowercase().contains(end), "{name} contains {end}");
            assert!(!asset.contains("<!--"), "{name} contains <!--");
            assert!(asset.ends_with('\n'), "{name} must end with a newline");
        }
    }
}

/// The page in headless Chromium, through [`crate::browser_test`]: drawing, scrubbing, keys,
/// playback, an empty page and the error hooks. Skipped with a visible note when Chromium is
/// missing, except under `PAMKIT_REQUIRE_BROWSER=1` (set by `.ci/run`), where that is an error. `PAMKIT_BROWSER_OUT=<folder>` keeps the pages and a
/// screenshot there.
#[cfg(test)]
mod browser_tests {
    use super::tests::jump_animation;
    use super::*;
    use crate::browser_test::{body_attributes, chromium, chromium_available, load, url};
    use std::path::PathBuf;
    use std::time::Instant;

    /// A fresh folder for one test run, removed on drop unless kept.
    struct Scratch {
        dir: PathBuf,
        keep: bool,
    }

    impl Drop for Scratch {
        fn drop(&mut self) {
            if !self.keep && !std::thread::panicking() {
                let _ = std::fs::remove_dir_all(&self.dir);
            }
        }
    }

    #[test]
    fn page_draws_scrubs_and_plays_in_chromium() {
        if !chromium_available("page_draws_scrubs_and_plays_in_chromium") {
            return;
        }
        let started = Instant::now();
        let kept = std::env::var_os("PAMKIT_BROWSER_OUT").map(PathBuf::from);
        let scratch = Scratch {
            dir: kept.clone().unwrap_or_else(|| {
                let nanos = std::time::SystemTime::now()
                    .duration_since(std::time::UNIX_EPOCH)
                    .unwrap()
                    .as_nanos();
                std::env::temp_dir().join(format!("pamkit-animation-{}-{nanos}", std::process::id()))
            }),
            keep: kept.is_some(),
        };
        let dir = &scratch.dir;
        std::fs::create_dir_all(dir).unwrap();

        let anim = jump_animation("Jump </script><b>test</b> & \"quotes\"");
        let n = anim.frames.len();
        let links = anim.link_names.len();
        let page = dir.join("jump.html");
        std::fs::write(&page, animation_html(&anim)).unwrap();
        let empty = dir.join("empty.html");
        let no_frames = Animation {
            title: "nothing".into(),
            link_names: vec![],
            frames: vec![],
            events: vec![],
            standing_height: f64::NAN,
        };
        std::fs::write(&empty, animation_html(&no_frames)).unwrap();
        // The error hooks must see a thrown error and a blocked outside image.
        let broken = dir.join("broken.html");
        let injected =
            "<img src=\"https://example.invalid/x.png\" alt=\"\"><script>throw new Error('boom')</script></body>";
        std::fs::write(&broken, animation_html(&anim).replace("</body>", injected)).unwrap();

        let last = n - 1;
        let scrub = n / 2;
        let screenshot = dir.join("jump.png");
        let (first, lastf, scrubbed, keyed, played, nothing, plain, errors) = std::thread::scope(|s| {
            let first = s.spawn(|| load(dir, &page, "frame0", "frame=0"));
            let lastf = s.spawn(|| load(dir, &page, "framelast", &format!("frame={last}")));
            let scrubbed = s.spawn(|| load(dir, &page, "scrub", &format!("scrub={scrub}")));
            let keyed = s.spawn(|| {
                load(
                    dir,
                    &page,
                    "keys",
                    "frame=10&keys=ArrowRight,ArrowRight,ArrowRight,ArrowLeft",
                )
            });
            let played = s.spawn(|| load(dir, &page, "play", "keys=Space"));
            let nothing = s.spawn(|| load(dir, &empty, "empty", "frame=0"));
            let plain = s.spawn(|| load(dir, &page, "plain", ""));
            let errors = s.spawn(|| {
                let dom = chromium(dir, "broken", &url(&broken, ""), &["--dump-dom".to_string()]);
                body_attributes(&dom)["data-errors"].clone()
            });
            let shot = s.spawn(|| {
                let args = [
                    format!("--screenshot={}", screenshot.display()),
                    "--window-size=900,700".to_string(),
                ];
                chromium(dir, "screenshot", &url(&page, &format!("frame={}", n * 2 / 5)), &args);
            });
            shot.join().unwrap();
            (
                first.join().unwrap(),
                lastf.join().unwrap(),
                scrubbed.join().unwrap(),
                keyed.join().unwrap(),
                played.join().unwrap(),
                nothing.join().unwrap(),
                plain.join().unwrap(),
                errors.join().unwrap(),
            )
        });

        let links_s = links.to_string();
        for (tag, a, frame) in [
            ("frame=0", &first, 0),
            ("frame=last", &lastf, last),
            ("scrub", &scrubbed, scrub),
        ] {
            assert_eq!(a["data-frame"], frame.to_string(), "{tag}: {a:?}");
            assert_eq!(a["data-segments"], links_s, "{tag}: {a:?}");
            assert_eq!(a["data-frame-count"], n.to_string(), "{tag}: {a:?}");
            assert!(
                a["data-pixels"].parse::<f64>().unwrap() > 0.0,
                "{tag}: nothing drawn: {a:?}"
            );
        }
        assert_ne!(first["data-checksum"], lastf["data-checksum"]);
        assert_ne!(first["data-checksum"], scrubbed["data-checksum"]);
        assert_ne!(first["data-pixels"], lastf["data-pixels"]);
        assert_eq!(keyed["data-frame"], "12", "{keyed:?}");
        // Space starts playback at 1x. How far it gets in the 2 s of virtual time depends on when
        // Chromium runs animation frames (on a busy machine, possibly none), so: still playing, or
        // stopped at the last frame.
        let played_to: usize = played["data-frame"].parse().unwrap();
        match played["data-playing"].as_str() {
            "1" => {}
            "0" => assert_eq!(played_to, last, "space did not start playback to the end: {played:?}"),
            _ => panic!("no data-playing: {played:?}"),
        }
        assert_eq!(nothing["data-segments"], "0", "{nothing:?}");
        assert_eq!(nothing["data-frame-count"], "0", "{nothing:?}");
        assert_eq!(plain["data-frame"], "0", "{plain:?}");
        assert_eq!(plain["data-segments"], links_s, "{plain:?}");
        assert!(!plain.contains_key("data-hooks"), "{plain:?}");
        assert!(errors.contains("boom"), "thrown error not recorded: {errors:?}");
        assert!(
            errors.contains("blocked by CSP: https://example.invalid/x.png"),
            "{errors:?}"
        );

        let png = std::fs::read(&screenshot).expect("screenshot written");
        assert_eq!(&png[1..4], b"PNG");
        let (w, h) = (
            u32::from_be_bytes(png[16..20].try_into().unwrap()),
            u32::from_be_bytes(png[20..24].try_into().unwrap()),
        );
        assert_eq!((w, h), (900, 700));
        eprintln!(
            "browser test: {} in {:.1} s{}",
            dir.display(),
            started.elapsed().as_secs_f64(),
            if scratch.keep { " (kept)" } else { "" }
        );
    }
}
