//! `viewer.html`: one self-contained page holding the page's code, three.js and the run.
//!
//! three.js ships only ES modules, and a page opened from `file://` may not fetch other
//! files. The page therefore carries an import map whose entries are `data:` URLs of the
//! vendored modules (`vendor/three/`, minified, base64): `three/core`, `three` and
//! `three/addons/controls/OrbitControls.js`. The run's data sits in a
//! `<script type="application/json">` element: the scene and events as JSON, the samples
//! as base64 of little-endian `Float64` (times) and `Float32` (everything else) arrays.

use std::path::{Path, PathBuf};

use base64::engine::general_purpose::STANDARD as B64;
use base64::Engine;
use serde_json::json;

use crate::record::Motion;
use crate::scene::{overlay, Scene};
use crate::ViewError;

/// The vendored three.js version (`vendor/three/README.md`).
pub const THREE_VERSION: &str = "0.187.0";

const THREE_CORE: &str = include_str!("../vendor/three/three.core.min.js");
const THREE_MODULE: &str = include_str!("../vendor/three/three.module.min.js");
const ORBIT_CONTROLS: &str = include_str!("../vendor/three/OrbitControls.min.js");
/// How the minified `three.module` imports the core; a `data:` URL has no directory to
/// resolve `./` against, so the page renames it to the import map's bare `three/core`.
const CORE_IMPORT: &str = "from\"./three.core.js\"";
const THREE_LICENSE: &str = include_str!("../vendor/three/LICENSE");
const TEMPLATE: &str = include_str!("../assets/viewer.html");
const SCRIPT: &str = include_str!("../assets/viewer.js");
const STYLE: &str = include_str!("../assets/viewer.css");

fn data_url(js: &str) -> String {
    format!("data:text/javascript;base64,{}", B64.encode(js))
}

fn hex(c: [u8; 3]) -> String {
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

fn escape_html(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The run as the page's JSON (see the module docs).
pub fn run_json(scene: &Scene, m: &Motion) -> serde_json::Value {
    let t: Vec<u8> = m.times().iter().flat_map(|v| v.to_le_bytes()).collect();
    let mut frames = Vec::with_capacity(4 * m.len() * m.stride());
    for k in 0..m.len() {
        for v in m.frame(k) {
            frames.extend_from_slice(&v.to_le_bytes());
        }
    }
    let [poses, contacts, com, speed] = m.layout();
    json!({
        "format": 1,
        "generator": concat!("strider-view ", env!("CARGO_PKG_VERSION")),
        "three": THREE_VERSION,
        "title": m.title,
        "scene": scene,
        "overlay": {
            "force": hex(overlay::FORCE),
            "com": hex(overlay::COM),
            "path": hex(overlay::PATH),
        },
        "motion": {
            "interval": m.interval(),
            "count": m.len(),
            "stride": m.stride(),
            "layout": {"poses": poses, "contacts": contacts, "com": com, "speed": speed},
            "t": B64.encode(t),
            "frames": B64.encode(frames),
            "touchdowns": m.touchdowns,
            "states": m.states,
            "steps": m.steps,
            "fall": m.fall,
            "info": m.info,
        },
    })
}

/// The page's HTML text.
pub fn viewer_html(scene: &Scene, m: &Motion) -> String {
    // Inside <script> only "</" could end the element early: JSON escapes '<' harmlessly.
    let data = run_json(scene, m).to_string().replace('<', "\\u003c");
    let import_map = json!({
        "imports": {
            "three/core": data_url(THREE_CORE),
            "three": data_url(&THREE_MODULE.replace(CORE_IMPORT, "from\"three/core\"")),
            "three/addons/controls/OrbitControls.js": data_url(ORBIT_CONTROLS),
        }
    })
    .to_string();
    let mut out = String::with_capacity(
        TEMPLATE.len() + SCRIPT.len() + STYLE.len() + import_map.len() + data.len() + 4096,
    );
    // The template's markers are replaced in one pass, so nothing inserted is re-scanned.
    let mut rest = TEMPLATE;
    while let Some(i) = rest.find("{{") {
        out.push_str(&rest[..i]);
        let end = rest[i..].find("}}").map_or(rest.len(), |j| i + j + 2);
        match &rest[i..end] {
            "{{TITLE}}" => out.push_str(&escape_html(&m.title)),
            "{{STYLE}}" => out.push_str(STYLE),
            "{{IMPORTMAP}}" => out.push_str(&import_map),
            "{{DATA}}" => out.push_str(&data),
            "{{SCRIPT}}" => out.push_str(SCRIPT),
            "{{LICENSE}}" => out.push_str(&escape_html(THREE_LICENSE).replace("--", "- -")),
            "{{THREE_VERSION}}" => out.push_str(THREE_VERSION),
            other => out.push_str(other),
        }
        rest = &rest[end..];
    }
    out.push_str(rest);
    out
}

/// Writes `dir/viewer.html` and returns its path.
pub fn write_viewer(dir: &Path, scene: &Scene, m: &Motion) -> Result<PathBuf, ViewError> {
    std::fs::create_dir_all(dir).map_err(|e| ViewError::io(dir, e))?;
    let path = dir.join("viewer.html");
    std::fs::write(&path, viewer_html(scene, m)).map_err(|e| ViewError::io(&path, e))?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::{Contact, Pose, Sample};
    use strider_biped::{Biped, BipedConfig};

    /// The module imports the core (and re-exports from it) by the specifier the page
    /// renames, and by no other, so no import is left unresolvable.
    #[test]
    fn the_core_import_is_the_one_renamed() {
        assert_eq!(THREE_MODULE.matches(CORE_IMPORT).count(), 2);
        assert_eq!(THREE_MODULE.matches("three.core.js").count(), 2);
        assert!(ORBIT_CONTROLS.contains("from\"three\""));
        assert!(!THREE_CORE.contains("import{") && !THREE_CORE.contains("from\""));
    }

    /// A 200-step 3D walk lasts ~182 s (0.91 s steps, `strider biped walk --mode 3d
    /// --controller lqr --aligner 0,0 --steps 200`); sampled every 2 ms as the walk does,
    /// its page must stay under 10 MB.
    #[test]
    fn a_200_step_walk_page_stays_under_10_mb() {
        let biped = Biped::new(BipedConfig::default()).unwrap();
        let scene = Scene::biped(&biped);
        let mut m = Motion::new(scene.bodies.len(), scene.feet.len());
        let poses = vec![
            Pose {
                position: [0.3, 0.1, 1.0],
                quaternion: [0.0, 0.0, 0.0, 1.0],
            };
            scene.bodies.len()
        ];
        let contacts = vec![Contact::default(); 2];
        for k in 0..91_000 {
            let t = k as f64 * 2e-3;
            m.push(&Sample {
                t,
                poses: &poses,
                contacts: &contacts,
                com: [0.5 * t, 0.0, 0.8],
                speed: 0.5,
            })
            .unwrap();
        }
        m.finish();
        let page = viewer_html(&scene, &m);
        assert!(m.len() > 10_000, "{}", m.len());
        assert!(page.len() < 10_000_000, "{} bytes", page.len());
        // The three.js modules are inside, and nothing is fetched from elsewhere.
        assert!(page.contains("\"three/core\":\"data:text/javascript;base64,"));
        assert!(!page.contains("src=\"http") && !page.contains("from 'http"));
    }
}
