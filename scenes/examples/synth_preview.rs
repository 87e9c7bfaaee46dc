//! Temporary: renders floors top-down to PPM and prints stats.
use scenes::synth::*;
use std::io::Write;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let houses: usize = args.get(1).map_or(4, |s| s.parse().unwrap());
    let render: usize = args.get(2).map_or(1, |s| s.parse().unwrap());
    let mut cfg = SynthConfig::default();
    let seed: u64 = args.get(3).map_or(0, |s| s.parse().unwrap());
    let first: usize = args.get(4).map_or(0, |s| s.parse().unwrap());
    if let Some(r) = args.get(5).filter(|s| *s != "x") {
        cfg.rooms_median = r.parse().unwrap();
        cfg.rooms_log_sd = 0.0;
        cfg.level_weights = vec![1.0];
    }
    let watch: Option<usize> = args.get(6).map(|s| s.parse().unwrap());
    let t = std::time::Instant::now();
    let mut sums = Vec::new();
    for i in first..first + houses {
        let (h, m) = generate_house(&cfg, seed, i).unwrap();
        if std::env::var("AREA").is_ok() {
            let v: Vec<f64> = std::env::var("AREA")
                .unwrap()
                .split(',')
                .map(|x| x.parse().unwrap())
                .collect();
            let minx = h
                .regions
                .iter()
                .map(|r| r.bbox.min[0])
                .fold(f64::MAX, f64::min);
            let miny = h
                .regions
                .iter()
                .map(|r| r.bbox.min[1])
                .fold(f64::MAX, f64::min);
            println!("floor min {minx} {miny}");
            for r in h.regions.iter().filter(|r| {
                r.level == 0
                    && r.bbox.max[0] > minx + v[0]
                    && r.bbox.min[0] < minx + v[1]
                    && r.bbox.max[1] > miny + v[2]
                    && r.bbox.min[1] < miny + v[3]
            }) {
                println!(
                    "region {} {:?} {:?}-{:?}",
                    r.index,
                    r.label,
                    &r.bbox.min[..2],
                    &r.bbox.max[..2]
                );
                for p in h.portals.iter().filter(|p| p.regions.contains(&r.index)) {
                    println!(
                        "   portal {} {:?} {} {:?}-{:?}",
                        p.index,
                        p.regions,
                        p.label,
                        &p.bbox.min[..2],
                        &p.bbox.max[..2]
                    );
                }
            }
        }
        if let Some(w) = watch {
            let r = &h.regions[w];
            println!(
                "region {w}: {:?} {:?} level {}",
                r.label, r.footprint, r.level
            );
            for p in h.portals.iter().filter(|p| p.regions.contains(&w)) {
                println!("  portal {:?} {} {:?}", p.regions, p.label, p.bbox);
            }
            for o in h.objects.iter().filter(|o| o.region == w) {
                println!(
                    "  object {:?} {:?}",
                    o.category.as_ref().map(|c| c.name.clone()),
                    o.obb
                );
            }
        }
        sums.push(HouseSummary::new(&h, Some(&m)));
        if i < first + render {
            for lvl in &h.levels {
                let px = 60.0; // px per metre
                let b = lvl.bbox;
                let (w, hh) = (
                    ((b.max[0] - b.min[0]) * px) as usize + 2,
                    ((b.max[1] - b.min[1]) * px) as usize + 2,
                );
                let mut img = vec![[255u8, 255, 255]; w * hh];
                let mut zb = vec![f32::NEG_INFINITY; w * hh];
                for r in h.regions.iter().filter(|r| r.level == lvl.index) {
                    let mesh = &m[&r.index];
                    for f in &mesh.faces {
                        let v: Vec<_> = f
                            .vertices
                            .iter()
                            .map(|&k| mesh.vertices[k as usize])
                            .collect();
                        if v[0].normal[2] < 0.5 {
                            continue;
                        }
                        let p: Vec<(f64, f64)> = v
                            .iter()
                            .map(|v| {
                                (
                                    (v.position[0] as f64 - b.min[0]) * px,
                                    (b.max[1] - v.position[1] as f64) * px,
                                )
                            })
                            .collect();
                        let z = v[0].position[2];
                        let (x0, x1) = (
                            p.iter()
                                .map(|q| q.0)
                                .fold(f64::MAX, f64::min)
                                .floor()
                                .max(0.0) as usize,
                            p.iter().map(|q| q.0).fold(f64::MIN, f64::max).ceil() as usize,
                        );
                        let (y0, y1) = (
                            p.iter()
                                .map(|q| q.1)
                                .fold(f64::MAX, f64::min)
                                .floor()
                                .max(0.0) as usize,
                            p.iter().map(|q| q.1).fold(f64::MIN, f64::max).ceil() as usize,
                        );
                        for y in y0..y1.min(hh) {
                            for x in x0..x1.min(w) {
                                let (px_, py_) = (x as f64 + 0.5, y as f64 + 0.5);
                                let e = |a: (f64, f64), b: (f64, f64)| {
                                    (b.0 - a.0) * (py_ - a.1) - (b.1 - a.1) * (px_ - a.0)
                                };
                                let (e0, e1, e2) = (e(p[0], p[1]), e(p[1], p[2]), e(p[2], p[0]));
                                if (e0 >= 0.0 && e1 >= 0.0 && e2 >= 0.0)
                                    || (e0 <= 0.0 && e1 <= 0.0 && e2 <= 0.0)
                                {
                                    if z >= zb[y * w + x] {
                                        zb[y * w + x] = z;
                                        img[y * w + x] = v[0].color;
                                    }
                                }
                            }
                        }
                    }
                }
                let path = format!("/tmp/synth_h{i}_l{}.ppm", lvl.index);
                let mut f = std::fs::File::create(&path).unwrap();
                write!(f, "P6 {w} {hh} 255\n").unwrap();
                for c in &img {
                    f.write_all(c).unwrap();
                }
                let n = h.regions.iter().filter(|r| r.level == lvl.index).count();
                println!("{path}: {n} regions");
            }
        }
    }
    let d = DatasetSummary {
        seed: 0,
        houses: sums,
    };
    println!("{:.2?}", t.elapsed());
    print!("{}", d.report());
}
