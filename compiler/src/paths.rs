//! Parameter paths: every value of a mission named by the spec's own names (issue 11).
//!
//! `seed`, `map.fr`, `map.threat.radar.mean.x`, `uav.hawk.speed.max`,
//! `uav.hawk.guidance.proximity`, `team.pair.k_tc`, `uav.alpha.start.heading`,
//! `uav.alpha.guidance.waypoints.0.x`. Segments: a block's kind and name, then keys (a two-word
//! key joins with `_`: `turn_rate`), then inside a value `x`/`y`/`z` for the items of a tuple of
//! up to three, `min`/`max` for the ends of a range, the index for list items and keyframes
//! (`at` for a keyframe's time). A clause's head (`start (x, y) …`) shares the clause's path.
//!
//! Uncertain values are named by their path (their draws are a function of it) and sweeps set
//! values by it; [`value_paths`] lists them, [`replace`] swaps the value at a path.

use sortie_dsl::{Item, MapEntry, Mission, Param, Span, TargetEntry, UavEntry, Value};

/// Every addressable value of `m`, in source order: its path and its span.
pub fn value_paths(m: &Mission) -> Vec<(String, Span)> {
    let mut out = Vec::new();
    let mut visit = |path: &str, v: &Value| out.push((path.to_string(), v.span()));
    walk_mission(m, &mut |p, v| visit(p, v));
    out
}

/// The path and span of every uncertain value (`normal(…)`, `uniform(…)`, …) of `m`, in source
/// order: what lowering needs to name a distribution, without a string per value of the mission
/// (a 10,000-threat map has 70,000 of them).
pub fn dist_paths(m: &Mission) -> Vec<(String, Span)> {
    let mut out = Vec::new();
    // Most missions hold no distribution: then there is nothing to name, and the walk below
    // (a path string built for every value) is skipped. `holds_dist` looks at every value the
    // walk visits and more, so it is false only when the walk would find none.
    if !m.items.iter().any(item_holds_dist) {
        return out;
    }
    walk_mission(m, &mut |p, v| {
        if let Value::Dist(d) = v {
            out.push((p.to_string(), d.span));
        }
    });
    out
}

/// The path of the value written at `span`, if it has one.
pub fn path_at(m: &Mission, span: Span) -> Option<String> {
    let mut found = None;
    walk_mission(m, &mut |p, v| {
        if found.is_none() && v.span() == span {
            found = Some(p.to_string());
        }
    });
    found
}

/// Replace the value at `path` by `new` (its spans are kept as given). `false` when no value has
/// that path.
pub fn replace(m: &mut Mission, path: &str, new: &Value) -> bool {
    let mut done = false;
    walk_mission_mut(m, &mut |p, v| {
        if !done && p == path {
            *v = new.clone();
            done = true;
        }
    });
    done
}

/// Replace the value written at `span` by `new`. `false` when there is none.
pub fn replace_at(m: &mut Mission, span: Span, new: &Value) -> bool {
    let mut done = false;
    walk_mission_mut(m, &mut |_, v| {
        if !done && v.span() == span {
            *v = new.clone();
            done = true;
        }
    });
    done
}

/// Whether any value of `item`'s params is, or holds at any depth, a distribution. Visits every
/// value [`walk_mission`] visits (and the heads of clauses, which it does not name).
fn item_holds_dist(item: &Item) -> bool {
    let params = |ps: &[Param]| ps.iter().any(|p| holds_dist(&p.value));
    match item {
        Item::Setting(p) => holds_dist(&p.value),
        Item::Map(map) => map.entries.iter().any(|e| match e {
            MapEntry::Param(p) => holds_dist(&p.value),
            MapEntry::Threat(t) => params(&t.params),
            MapEntry::Zone(z) => params(&z.params),
        }),
        Item::Target(t) | Item::Intruder(t) => t.entries.iter().any(|e| match e {
            TargetEntry::Param(p) => holds_dist(&p.value),
            _ => false,
        }),
        Item::Uav(u) => u.entries.iter().any(|e| match e {
            UavEntry::Param(p) => holds_dist(&p.value),
            UavEntry::Guidance(g) => params(&g.params),
        }),
        Item::Team(t) => params(&t.params),
        Item::Terrain(t) => params(&t.params),
        Item::Predict(p) => params(&p.params),
        Item::Rule(_) | Item::Check(_) | Item::ProbRule(_) | Item::Expect(_) => false,
    }
}

fn holds_dist(v: &Value) -> bool {
    match v {
        Value::Dist(_) => true,
        Value::Tuple(items, _) | Value::List(items, _) => items.iter().any(holds_dist),
        Value::Range(a, b, _) => holds_dist(a) || holds_dist(b),
        Value::Timed(keys, _) => keys
            .iter()
            .any(|k| holds_dist(&k.value) || holds_dist(&k.at)),
        Value::With(head, subs, _) => holds_dist(head) || subs.iter().any(|s| holds_dist(&s.value)),
        Value::Params(subs, _) | Value::Block(subs, _) => subs.iter().any(|s| holds_dist(&s.value)),
        Value::Number(_) | Value::Quantity(_) | Value::Ident(_) | Value::Str(_) => false,
    }
}

fn key_segment(key: &str) -> String {
    key.replace(' ', "_")
}

fn join(prefix: &str, seg: &str) -> String {
    if prefix.is_empty() {
        seg.to_string()
    } else {
        format!("{prefix}.{seg}")
    }
}

fn item_prefix_and_params(item: &Item) -> Vec<(String, &[Param])> {
    match item {
        Item::Setting(p) => vec![(String::new(), std::slice::from_ref(p))],
        Item::Map(map) => map
            .entries
            .iter()
            .map(|e| match e {
                MapEntry::Param(p) => ("map".to_string(), std::slice::from_ref(p)),
                MapEntry::Threat(t) => (format!("map.threat.{}", t.name.node), &t.params[..]),
                MapEntry::Zone(z) => (format!("map.zone.{}", z.name.node), &z.params[..]),
            })
            .collect(),
        Item::Target(t) | Item::Intruder(t) => {
            let kind = if matches!(item, Item::Target(_)) {
                "target"
            } else {
                "intruder"
            };
            t.entries
                .iter()
                .filter_map(|e| match e {
                    TargetEntry::Param(p) => {
                        Some((format!("{kind}.{}", t.name.node), std::slice::from_ref(p)))
                    }
                    _ => None,
                })
                .collect()
        }
        Item::Uav(u) => u
            .entries
            .iter()
            .map(|e| match e {
                UavEntry::Param(p) => (format!("uav.{}", u.name.node), std::slice::from_ref(p)),
                UavEntry::Guidance(g) => (format!("uav.{}.guidance", u.name.node), &g.params[..]),
            })
            .collect(),
        Item::Team(t) => vec![(format!("team.{}", t.name.node), &t.params[..])],
        Item::Terrain(t) => vec![("terrain".to_string(), &t.params[..])],
        Item::Predict(p) => vec![(format!("predict.{}", p.name.node), &p.params[..])],
        Item::Rule(_) | Item::Check(_) | Item::ProbRule(_) | Item::Expect(_) => vec![],
    }
}

fn walk_mission(m: &Mission, f: &mut dyn FnMut(&str, &Value)) {
    for item in &m.items {
        for (prefix, params) in item_prefix_and_params(item) {
            for p in params {
                walk_value(&join(&prefix, &key_segment(&p.key.node)), &p.value, f);
            }
        }
    }
}

fn walk_value(path: &str, v: &Value, f: &mut dyn FnMut(&str, &Value)) {
    f(path, v);
    walk_children(path, v, f);
}

fn tuple_segment(i: usize, n: usize) -> String {
    match (n <= 3, i) {
        (true, 0) => "x".into(),
        (true, 1) => "y".into(),
        (true, 2) => "z".into(),
        _ => i.to_string(),
    }
}

fn walk_children(path: &str, v: &Value, f: &mut dyn FnMut(&str, &Value)) {
    match v {
        Value::Tuple(items, _) => {
            for (i, it) in items.iter().enumerate() {
                walk_value(&join(path, &tuple_segment(i, items.len())), it, f);
            }
        }
        Value::List(items, _) => {
            for (i, it) in items.iter().enumerate() {
                walk_value(&join(path, &i.to_string()), it, f);
            }
        }
        Value::Range(a, b, _) => {
            walk_value(&join(path, "min"), a, f);
            walk_value(&join(path, "max"), b, f);
        }
        Value::Timed(keys, _) => {
            for (i, k) in keys.iter().enumerate() {
                let p = join(path, &i.to_string());
                walk_value(&p, &k.value, f);
                walk_value(&join(&p, "at"), &k.at, f);
            }
        }
        Value::With(head, subs, _) => {
            walk_children(path, head, f);
            for s in subs {
                walk_value(&join(path, &key_segment(&s.key.node)), &s.value, f);
            }
        }
        Value::Params(subs, _) | Value::Block(subs, _) => {
            for s in subs {
                walk_value(&join(path, &key_segment(&s.key.node)), &s.value, f);
            }
        }
        Value::Number(_)
        | Value::Quantity(_)
        | Value::Ident(_)
        | Value::Str(_)
        | Value::Dist(_) => {}
    }
}

fn item_params_mut(item: &mut Item) -> Vec<(String, &mut [Param])> {
    match item {
        Item::Setting(p) => vec![(String::new(), std::slice::from_mut(p))],
        Item::Map(map) => map
            .entries
            .iter_mut()
            .map(|e| match e {
                MapEntry::Param(p) => ("map".to_string(), std::slice::from_mut(p)),
                MapEntry::Threat(t) => (format!("map.threat.{}", t.name.node), &mut t.params[..]),
                MapEntry::Zone(z) => (format!("map.zone.{}", z.name.node), &mut z.params[..]),
            })
            .collect(),
        Item::Target(t) | Item::Intruder(t) => {
            // Targets and intruders share a type; the kind is decided by the caller below.
            let name = t.name.node.clone();
            t.entries
                .iter_mut()
                .filter_map(|e| match e {
                    TargetEntry::Param(p) => Some((name.clone(), std::slice::from_mut(p))),
                    _ => None,
                })
                .collect()
        }
        Item::Uav(u) => {
            let name = u.name.node.clone();
            u.entries
                .iter_mut()
                .map(|e| match e {
                    UavEntry::Param(p) => (format!("uav.{name}"), std::slice::from_mut(p)),
                    UavEntry::Guidance(g) => (format!("uav.{name}.guidance"), &mut g.params[..]),
                })
                .collect()
        }
        Item::Team(t) => vec![(format!("team.{}", t.name.node), &mut t.params[..])],
        Item::Terrain(t) => vec![("terrain".to_string(), &mut t.params[..])],
        Item::Predict(p) => vec![(format!("predict.{}", p.name.node), &mut p.params[..])],
        Item::Rule(_) | Item::Check(_) | Item::ProbRule(_) | Item::Expect(_) => vec![],
    }
}

fn walk_mission_mut(m: &mut Mission, f: &mut dyn FnMut(&str, &mut Value)) {
    for item in &mut m.items {
        let kind = match item {
            Item::Target(_) => Some("target"),
            Item::Intruder(_) => Some("intruder"),
            _ => None,
        };
        for (prefix, params) in item_params_mut(item) {
            let prefix = match kind {
                Some(k) => format!("{k}.{prefix}"),
                None => prefix,
            };
            for p in params {
                walk_value_mut(&join(&prefix, &key_segment(&p.key.node)), &mut p.value, f);
            }
        }
    }
}

fn walk_value_mut(path: &str, v: &mut Value, f: &mut dyn FnMut(&str, &mut Value)) {
    f(path, v);
    walk_children_mut(path, v, f);
}

fn walk_children_mut(path: &str, v: &mut Value, f: &mut dyn FnMut(&str, &mut Value)) {
    match v {
        Value::Tuple(items, _) => {
            let n = items.len();
            for (i, it) in items.iter_mut().enumerate() {
                walk_value_mut(&join(path, &tuple_segment(i, n)), it, f);
            }
        }
        Value::List(items, _) => {
            for (i, it) in items.iter_mut().enumerate() {
                walk_value_mut(&join(path, &i.to_string()), it, f);
            }
        }
        Value::Range(a, b, _) => {
            walk_value_mut(&join(path, "min"), a, f);
            walk_value_mut(&join(path, "max"), b, f);
        }
        Value::Timed(keys, _) => {
            for (i, k) in keys.iter_mut().enumerate() {
                let p = join(path, &i.to_string());
                walk_value_mut(&p, &mut k.value, f);
                walk_value_mut(&join(&p, "at"), &mut k.at, f);
            }
        }
        Value::With(head, subs, _) => {
            walk_children_mut(path, head, f);
            for s in subs {
                walk_value_mut(&join(path, &key_segment(&s.key.node)), &mut s.value, f);
            }
        }
        Value::Params(subs, _) | Value::Block(subs, _) => {
            for s in subs {
                walk_value_mut(&join(path, &key_segment(&s.key.node)), &mut s.value, f);
            }
        }
        Value::Number(_)
        | Value::Quantity(_)
        | Value::Ident(_)
        | Value::Str(_)
        | Value::Dist(_) => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn demo() -> Mission {
        let src = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../specs/demo.mission"
        ))
        .unwrap();
        crate::frontend::parse(&src).unwrap()
    }

    #[test]
    fn demo_paths_use_the_specs_names() {
        let paths: Vec<String> = value_paths(&demo()).into_iter().map(|(p, _)| p).collect();
        for want in [
            "seed",
            "map.fr",
            "map.threat.radar.mean.x",
            "map.threat.radar.sigma",
            "map.threat.sam.sigma.1.at",
            "uav.alpha.speed.max",
            "uav.alpha.start.x",
            "uav.alpha.start.heading",
            "uav.alpha.turn_rate",
            "uav.bravo.guidance.waypoints.0.x",
            "map.zone.mast.radius",
        ] {
            assert!(
                paths.iter().any(|p| p == want),
                "{want} missing from {paths:?}"
            );
        }
        // The mutable walk names values the same way.
        let mut m = demo();
        let mut mut_paths = Vec::new();
        walk_mission_mut(&mut m, &mut |p, _| mut_paths.push(p.to_string()));
        assert_eq!(paths, mut_paths);
    }

    /// `dist_paths` skips its walk when no item holds a distribution: on every spec, every ui
    /// case and a mission with one distribution in each kind of place, it equals the walk
    /// itself (every visited value, kept when it is a distribution).
    #[test]
    fn dist_paths_equals_the_full_walk() {
        let full = |m: &Mission| {
            let mut out = Vec::new();
            walk_mission(m, &mut |p, v| {
                if let Value::Dist(d) = v {
                    out.push((p.to_string(), d.span));
                }
            });
            out
        };
        let root = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
        let mut files: Vec<_> = ["specs", "compiler/tests/ui"]
            .iter()
            .flat_map(|d| std::fs::read_dir(format!("{root}/{d}")).unwrap())
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "mission"))
            .collect();
        files.sort();
        let mut with_dists = 0;
        let mut parsed = 0;
        for f in &files {
            let Ok(m) = crate::frontend::parse(&std::fs::read_to_string(f).unwrap()) else {
                continue;
            };
            parsed += 1;
            let want = full(&m);
            with_dists += usize::from(!want.is_empty());
            assert_eq!(dist_paths(&m), want, "{}", f.display());
        }
        assert!(
            parsed > 50 && with_dists >= 3,
            "{parsed} parsed, {with_dists} with dists"
        );
        let src = r#"mission "d" {
  seed 1
  area x -10 km .. 10 km, y -10 km .. uniform(9 km, 11 km)
  duration 10 min
  step 3 s
  map {
    fr normal(0.005 /km^2, 0.0001 /km^2)
    threat a gaussian { mean (0 km, 0 km) at 0 s, (1 km, normal(1 km, 10 m)) at 60 s  sigma (1 km, 1 km) }
  }
  uav u {
    start (0 km, 0 km) heading choice(10 deg, 20 deg) speed 20 m/s
    speed 10 m/s .. 30 m/s
    accel -1 m/s^2 .. 1 m/s^2
    turn rate 10 deg/s
    guidance tps { waypoints [(1 km, 1 km) within uniform(100 m, 200 m)] }
  }
}
"#;
        let m = crate::frontend::parse(src).unwrap();
        let got: Vec<String> = dist_paths(&m).into_iter().map(|(p, _)| p).collect();
        assert_eq!(
            got,
            [
                "area.y.max",
                "map.fr",
                "map.threat.a.mean.1.y",
                "uav.u.start.heading",
                "uav.u.guidance.waypoints.0.within"
            ]
        );
        assert_eq!(dist_paths(&m), full(&m));
    }

    #[test]
    fn replace_swaps_exactly_one_value() {
        let mut m = demo();
        let new = Value::Number(sortie_dsl::Number {
            text: "11".into(),
            span: Span::DUMMY,
        });
        assert!(replace(&mut m, "seed", &new));
        assert!(!replace(&mut m, "map.nothing", &new));
        let seed = m.items.iter().find_map(|i| match i {
            Item::Setting(p) if p.key.node == "seed" => Some(p.value.clone()),
            _ => None,
        });
        assert_eq!(seed, Some(new));
    }
}
