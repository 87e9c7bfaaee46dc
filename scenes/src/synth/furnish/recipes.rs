//! The recipes, one per room type: which objects a room of that type gets, and how they are
//! placed relative to the walls, the doors and each other.

use rand::Rng;

use super::*;

impl<R: Rng> Furnisher<'_, R> {
    pub(super) fn bedroom(&mut self) {
        let beds = [
            ("king", 1.93, 2.03),
            ("queen", 1.52, 2.03),
            ("full", 1.37, 1.91),
            ("twin", 0.99, 1.91),
        ];
        let side = self.inner.min_side();
        let first = if side >= 3.6 {
            self.rng.random_range(0..2)
        } else if side >= 2.9 {
            self.rng.random_range(1..3)
        } else {
            self.rng.random_range(2..4)
        };
        let mut bed = None;
        for &(class, w, d) in &beds[first..] {
            let s = self
                .spec(&Kind {
                    w: (w, w),
                    d: (d, d),
                    ..kind::BED
                })
                .with_support(uniform(self.rng, 0.5, 0.62))
                .with_class(class);
            bed = self.wall(&s, Align::Center);
            if bed.is_some() {
                break;
            }
        }
        if let Some(b) = bed {
            let (bw, bd) = (self.items[b].width(), self.items[b].depth());
            let color = pal::pick(self.rng, pal::TEXTILE);
            let n = if bw < 1.2 { 1 } else { 2 };
            for k in 0..n {
                let mut s = self.spec(&Kind {
                    w: (
                        (bw / n as f64 - 0.12).min(0.7),
                        (bw / n as f64 - 0.08).min(0.75),
                    ),
                    ..kind::PILLOW
                });
                s.color = color;
                let a = if n == 1 {
                    0.0
                } else {
                    (k as f64 - 0.5) * bw / 2.0
                };
                self.on_top(b, &s, a, -bd / 2.0 + 0.09 + s.d / 2.0);
            }
            for right in [false, true] {
                if self.p(0.8) {
                    let s = self.spec(&kind::NIGHTSTAND);
                    let ns = self.beside(b, &s, right, 0.05);
                    self.lamp_on(ns, 0.6);
                }
            }
            if self.p(0.4) {
                let s = self.spec(&kind::PICTURE);
                self.above(b, &s, 1.25);
            }
        }
        if self.p(0.65)
            && let Some(d) = self.put_wall(&kind::DRESSER, Align::Any)
            && self.p(0.25)
        {
            let t = self.tv((0.6, 0.9));
            let dd = self.items[d].depth();
            self.on_top(d, &t, 0.0, -dd / 2.0 + 0.06);
        }
        if self.p(0.3) {
            self.put_wall(&kind::WARDROBE, Align::End);
        }
        if self.p(0.25) {
            self.desk_with_chair();
        }
        if self.p(0.2) {
            self.put_corner(&kind::ARMCHAIR);
        }
        if self.p(0.3) {
            self.put_corner(&kind::PLANT);
        }
        if self.p(0.3) {
            self.put_on_wall(&kind::CURTAIN, Align::Center, 0.6);
        }
    }

    pub(super) fn desk_with_chair(&mut self) -> Option<usize> {
        let d = self.put_wall(&kind::DESK, Align::Any)?;
        let c = self.spec(&kind::OFFICE_CHAIR);
        self.front(d, &c, 0.05, true);
        if self.p(0.6) {
            let m = self.spec(&kind::MONITOR);
            let dd = self.items[d].depth();
            self.on_top(d, &m, 0.0, -dd / 2.0 + 0.12);
        }
        Some(d)
    }

    pub(super) fn sink_with_mirror(&mut self) {
        if self.p(0.7)
            && let Some(v) = self.put_wall_fit(&kind::VANITY, Align::Any, 0.6)
        {
            let vw = self.items[v].width();
            let n = if vw >= 1.3 { 2 } else { 1 };
            for k in 0..n {
                let sink = self.spec(&kind::VANITY_SINK);
                let a = if n == 1 {
                    0.0
                } else {
                    (k as f64 - 0.5) * vw / 2.0
                };
                self.on_top(v, &sink, a, 0.0);
            }
            let m = self.mirror((0.5, vw.max(0.55)), (0.6, 0.9));
            self.above(v, &m, 1.05);
            return;
        }
        if let Some(sk) = self.put_wall(&kind::PEDESTAL_SINK, Align::Any) {
            let m = self.mirror((0.45, 0.6), (0.6, 0.8));
            self.above(sk, &m, 1.05);
        }
    }

    pub(super) fn bathroom(&mut self) {
        self.put_wall(&kind::TOILET, Align::Any);
        self.sink_with_mirror();
        let tub = if self.p(0.6) {
            self.put_wall(&kind::BATHTUB, Align::End)
        } else {
            None
        };
        if tub.is_none() {
            self.put_wall(&kind::SHOWER, Align::End);
        }
        let towels = self.rng.random_range(1..=2);
        for _ in 0..towels {
            let s = self.spec(&kind::TOWEL);
            let z0 = uniform(self.rng, 0.9, 1.1);
            self.on_wall(&s, Align::Any, z0);
        }
        if self.p(0.3) {
            let s = self.shelf("linen shelf");
            let s = Spec {
                w: q(s.w.min(0.8)),
                ..s
            };
            self.wall(&s, Align::End);
        }
        if self.p(0.1) {
            self.put_corner(&kind::PLANT);
        }
    }

    pub(super) fn toilet_room(&mut self) {
        self.put_wall(&kind::TOILET, Align::Any);
        if let Some(sk) = self.put_on_wall(&kind::HAND_BASIN, Align::Any, 0.72) {
            let m = self.mirror((0.35, 0.45), (0.45, 0.6));
            self.above(sk, &m, 1.05);
        }
        self.put_on_wall(&kind::TOWEL, Align::Any, 0.95);
    }

    pub(super) fn closet(&mut self) {
        let n = self.rng.random_range(1..=2);
        for _ in 0..n {
            self.put_wall_fit(&kind::HANGING_CLOTHES, Align::Any, 0.5);
        }
        self.shelves("shelf", 1, 0.5);
        if self.p(0.3) {
            self.put_wall(&kind::CHEST_OF_DRAWERS, Align::Any);
        }
        if self.p(0.4) {
            self.put_corner(&kind::BOXES);
        }
    }

    pub(super) fn kitchen(&mut self) {
        if let Some(c) = self.put_wall_fit(&kind::COUNTER, Align::End, 1.0) {
            let (cw, cd) = (self.items[c].width(), self.items[c].depth());
            let sink = self.spec(&kind::KITCHEN_SINK);
            let slack = ((cw - sink.w) / 2.0 - 0.05).max(0.0);
            let a = uniform(self.rng, -slack, slack);
            self.on_top(c, &sink, a, 0.0);
            let right = self.p(0.5);
            let stove = self.spec(&kind::STOVE);
            if self.beside(c, &stove, right, 0.02).is_none() {
                self.wall(&stove, Align::Any);
            }
            let fridge = self.spec(&kind::FRIDGE);
            if self.beside(c, &fridge, !right, 0.02).is_none() {
                self.wall(&fridge, Align::End);
            }
            if self.p(0.5) {
                let m = self.spec(&kind::MICROWAVE);
                let a = (cw - m.w) / 2.0 - 0.02;
                let a = if self.p(0.5) { a } else { -a };
                self.on_top(c, &m, a, -cd / 2.0 + m.d / 2.0 + 0.02);
            }
        }
        if self.p(0.5) {
            self.put_wall_fit(&kind::SECOND_COUNTER, Align::End, 1.0);
        }
        if self.inner.min_side() >= 3.4 && self.p(0.6) {
            if let Some(i) = self.put_center(&kind::KITCHEN_ISLAND)
                && self.p(0.6)
            {
                let stool = |f: &mut Self| f.spec(&kind::KITCHEN_STOOL);
                self.around(i, &stool, 3, false);
            }
        } else if self.p(0.35) {
            self.seated_table(&kind::KITCHEN_TABLE, &kind::CHAIR, 4, false);
        }
        if self.p(0.3) {
            self.put_wall(&kind::PANTRY_CABINET, Align::End);
        }
        if self.p(0.2) {
            self.put_corner(&kind::PLANT);
        }
    }

    pub(super) fn dining(&mut self) {
        if let Some(t) = self.seated_table(&kind::DINING_TABLE, &kind::CHAIR, 8, true)
            && self.p(0.5)
        {
            let l = self.spec(&kind::PENDANT_LAMP);
            let z0 = uniform(self.rng, 1.55, 1.75);
            self.hang_over(t, &l, z0);
        }
        if self.p(0.5) {
            self.put_wall(&kind::SIDEBOARD, Align::Center);
        }
        if self.p(0.3) {
            self.put_corner(&kind::PLANT);
        }
        if self.p(0.5) {
            self.pictures(1);
        }
    }

    pub(super) fn living(&mut self) {
        let big_tv = self.label == RegionLabel::TvRoom;
        let sofa = self.put_wall(&kind::SOFA, Align::Center);
        if let Some(sf) = sofa {
            let (sw, sd) = (self.items[sf].width(), self.items[sf].depth());
            let n = self.rng.random_range(2..=3);
            let color = pal::pick(self.rng, pal::TEXTILE);
            for k in 0..n {
                let mut c = self.spec(&kind::CUSHION);
                c.color = color;
                let inner = sw - 0.5;
                let a = -inner / 2.0 + inner * (k as f64 + 0.5) / n as f64;
                self.on_top(sf, &c, a, -sd / 2.0 + 0.21 + c.d / 2.0);
            }
            let coffee = if self.p(0.8) {
                let t = self.spec(&kind::COFFEE_TABLE);
                self.front(sf, &t, 0.45, false)
            } else {
                None
            };
            if let Some(ct) = coffee {
                for right in [false, true] {
                    if self.p(0.45) {
                        let a = self.spec(&kind::ARMCHAIR);
                        self.flank(ct, &a, right, 0.35);
                    }
                }
            }
            let stand = self.spec(&kind::TV_STAND);
            let tv_w: (f64, f64) = if big_tv { (1.3, 1.8) } else { (0.95, 1.45) };
            if self.p(0.6)
                && let Some(st) = self.opposite(sf, &stand, 0.0)
            {
                let t = self.tv((tv_w.0.min(stand.w), tv_w.1.min(stand.w)));
                let dd = self.items[st].depth();
                self.on_top(st, &t, 0.0, -dd / 2.0 + 0.08);
            } else {
                let t = self.tv(tv_w);
                self.opposite(sf, &t, 1.0);
            }
            if self.p(0.4) {
                let t = self.spec(&kind::SIDE_TABLE);
                let right = self.p(0.5);
                let st = self.beside(sf, &t, right, 0.05);
                self.lamp_on(st, 0.5);
            }
            if self.p(0.5) {
                let p = self.spec(&kind::PICTURE);
                self.above(sf, &p, 1.2);
            }
        }
        if big_tv && self.p(0.5) {
            self.put_wall(&kind::SMALL_SOFA, Align::Center);
        }
        if self.label == RegionLabel::Lounge {
            let n = self.rng.random_range(1..=3);
            for _ in 0..n {
                self.put_wall(&kind::LOUNGE_CHAIR, Align::Any);
            }
        }
        if matches!(
            self.label,
            RegionLabel::LivingRoom | RegionLabel::FamilyRoom
        ) && self.p(0.25)
        {
            self.put_wall(&kind::FIREPLACE, Align::Center);
        }
        if self.p(0.35) {
            let s = self.shelf("bookshelf");
            self.wall(&s, Align::Any);
        }
        if self.label == RegionLabel::FamilyRoom && self.p(0.3) {
            self.seated_table(&kind::GAME_TABLE, &kind::CHAIR, 4, false);
        }
        let plants = self.rng.random_range(0..=2);
        for _ in 0..plants {
            self.put_corner(&kind::PLANT);
        }
        if self.p(0.3) {
            self.put_corner(&kind::FLOOR_LAMP);
        }
    }

    pub(super) fn office(&mut self) {
        self.desk_with_chair();
        if self.inner.min_side() >= 3.2 && self.p(0.35) {
            self.desk_with_chair();
        }
        if self.p(0.7) {
            let s = self.shelf("bookshelf");
            self.wall(&s, Align::Any);
        }
        if self.p(0.5) {
            self.put_wall(&kind::FILING_CABINET, Align::End);
        }
        if self.p(0.3) {
            self.put_on_wall(&kind::WHITEBOARD, Align::Center, 0.9);
        }
        if self.p(0.3) {
            self.put_corner(&kind::PLANT);
        }
    }

    pub(super) fn entryway(&mut self) {
        if self.p(0.5) {
            self.put_wall(&kind::ENTRY_BENCH, Align::Any);
        }
        if self.p(0.4) {
            self.put_wall(&kind::SHOE_CABINET, Align::Any);
        }
        if self.p(0.4) {
            self.put_corner(&kind::COAT_RACK);
        }
        if self.p(0.3) {
            self.put_wall(&kind::CONSOLE_TABLE, Align::Any);
        }
        if self.p(0.5) {
            let s = self.mirror((0.5, 0.9), (0.7, 1.1));
            self.on_wall(&s, Align::Any, 0.9);
        }
        if self.p(0.4) {
            self.put_corner(&kind::PLANT);
        }
    }

    pub(super) fn hallway(&mut self) {
        let n = self.rng.random_range(0..=3);
        self.pictures(n);
        if self.inner.min_side() >= 1.75 {
            if self.p(0.3) {
                let s = self.spec(&kind::PLANT);
                let s = Spec {
                    w: q(s.w.min(0.4)),
                    d: q(s.d.min(0.4)),
                    ..s
                };
                self.corner(&s);
            }
            if self.p(0.2) {
                self.put_wall(&kind::HALL_TABLE, Align::Any);
            }
        }
    }

    pub(super) fn stairs(&mut self, height: f64, level_above: bool) {
        let s = if level_above {
            let h = height - 0.02;
            self.spec(&Kind {
                h: (h, h),
                ..kind::STAIRS
            })
        } else {
            self.spec(&kind::STAIR_WELL)
        };
        if self.wall(&s, Align::Center).is_none() {
            let s = s.with_width(1.9);
            self.wall(&s, Align::Any);
        }
    }

    pub(super) fn laundry(&mut self) {
        if let Some(wm) = self.put_wall(&kind::WASHER, Align::End) {
            let d = self.spec(&kind::DRYER);
            let right = self.p(0.5);
            if self.beside(wm, &d, right, 0.03).is_none() {
                self.beside(wm, &d, !right, 0.03);
            }
        }
        if self.p(0.45) {
            self.put_wall(&kind::UTILITY_SINK, Align::Any);
        }
        if self.p(0.5) {
            self.shelves("shelf", 1, 0.6);
        }
        if self.p(0.3) {
            self.put_wall_fit(&kind::FOLDING_COUNTER, Align::Any, 0.8);
        }
        if self.p(0.4) {
            self.put_corner(&kind::LAUNDRY_BASKET);
        }
    }

    pub(super) fn utility(&mut self) {
        if self.p(0.6) {
            self.put_corner(&kind::WATER_HEATER);
        }
        if self.p(0.3) {
            self.put_wall(&kind::FURNACE, Align::Any);
        }
        let n = self.rng.random_range(1..=2);
        self.shelves("shelf", n, 0.6);
        if self.p(0.4) {
            self.put_wall(&kind::UTILITY_CABINET, Align::Any);
        }
        if self.p(0.5) {
            self.put_corner(&kind::BOXES);
        }
    }

    pub(super) fn garage(&mut self) {
        self.put_center(&kind::CAR);
        let n = self.rng.random_range(1..=2);
        self.shelves("shelf", n, 0.6);
        if self.p(0.5) {
            self.put_wall(&kind::WORKBENCH, Align::Any);
        }
        if self.p(0.4) {
            self.put_wall(&kind::TOOL_CABINET, Align::Any);
        }
        if self.p(0.5) {
            self.put_corner(&kind::BOXES);
        }
    }

    pub(super) fn outdoor(&mut self) {
        self.put_wall_fit(&kind::RAILING, Align::Center, 1.0);
        if self.p(0.6) {
            self.seated_table(&kind::OUTDOOR_TABLE, &kind::CHAIR, 4, false);
        }
        if self.p(0.5) {
            self.put_wall(&kind::GARDEN_BENCH, Align::Any);
        }
        if self.label != RegionLabel::Balcony && self.p(0.3) {
            self.put_wall(&kind::GRILL, Align::End);
        }
        let plants = self.rng.random_range(1..=4);
        for _ in 0..plants {
            self.put_corner(&kind::PLANT);
        }
    }

    pub(super) fn rec_room(&mut self) {
        self.put_center(&kind::POOL_TABLE);
        if self.p(0.5) {
            self.put_wall(&kind::SMALL_SOFA, Align::Center);
        }
        if self.p(0.4) {
            let t = self.tv((1.0, 1.5));
            self.on_wall(&t, Align::Center, 1.0);
        }
        if self.p(0.3) {
            let s = self.shelf("shelf");
            self.wall(&s, Align::Any);
        }
        if self.p(0.3) {
            self.seated_table(&kind::CARD_TABLE, &kind::CHAIR, 4, false);
        }
    }

    pub(super) fn workout(&mut self) {
        self.put_wall(&kind::TREADMILL, Align::Any);
        if self.p(0.7) {
            self.put_center(&kind::WEIGHT_BENCH);
        }
        if self.p(0.6) {
            self.put_wall(&kind::WEIGHT_RACK, Align::Any);
        }
        if self.p(0.5) {
            self.put_wall(&kind::EXERCISE_BIKE, Align::Any);
        }
        if self.p(0.6) {
            let s = self.mirror((1.4, 2.4), (1.2, 1.5));
            self.on_wall(&s, Align::Center, 0.5);
        }
    }

    pub(super) fn library(&mut self) {
        let n = self.rng.random_range(2..=4);
        self.shelves("bookshelf", n, 0.8);
        if self.p(0.6) {
            self.seated_table(&kind::READING_TABLE, &kind::CHAIR, 6, false);
        }
        if self.p(0.5) {
            self.put_corner(&kind::ARMCHAIR);
        }
        if self.p(0.4) {
            self.put_corner(&kind::FLOOR_LAMP);
        }
    }

    pub(super) fn meeting(&mut self) {
        let classroom = self.label == RegionLabel::Classroom;
        if classroom {
            self.put_on_wall(&kind::BLACKBOARD, Align::Center, 0.9);
            // Rows of desks facing the room's long axis, each with its chair.
            let n = self.rng.random_range(6..=16);
            for _ in 0..n {
                if let Some(di) = self.put_center(&kind::SCHOOL_DESK) {
                    let c = self.spec(&kind::CHAIR);
                    self.front(di, &c, 0.05, true);
                }
            }
            return;
        }
        self.seated_table(&kind::CONFERENCE_TABLE, &kind::CHAIR, 12, true);
        if self.p(0.7) {
            let t = self.tv((1.2, 1.8));
            self.on_wall(&t, Align::Center, 1.0);
        }
        if self.p(0.3) {
            self.put_wall(&kind::MEETING_CABINET, Align::Any);
        }
        if self.p(0.3) {
            self.put_corner(&kind::PLANT);
        }
    }

    pub(super) fn bar(&mut self) {
        if let Some(c) = self.put_wall_fit(&kind::BAR_COUNTER, Align::Center, 1.2) {
            let n = self.rng.random_range(2..=4);
            let cw = self.items[c].width();
            for k in 0..n {
                let st = self.spec(&kind::BAR_STOOL);
                let a = -cw / 2.0 + cw * (k as f64 + 0.5) / n as f64;
                let it = &self.items[c];
                let p = it.point(a, it.depth() / 2.0 + 0.1 + st.d / 2.0);
                let f = [-it.forward[0], -it.forward[1]];
                let item = self.item(&st, oriented(q(p[0]), q(p[1]), f, st.w, st.d), f, 0.0, None);
                self.accept(item);
            }
        }
        if self.p(0.6) {
            let s = self.shelf("liquor shelf");
            self.wall(&s, Align::Any);
        }
        if self.p(0.4) {
            self.put_wall(&kind::WINE_FRIDGE, Align::End);
        }
        if self.p(0.4) {
            self.seated_table(&kind::BAR_TABLE, &kind::BAR_STOOL, 3, false);
        }
    }

    pub(super) fn booth(&mut self) {
        if let Some(t) = self.put_center(&kind::BOOTH_TABLE) {
            let bench = |f: &mut Self| {
                let w = f.items[t].depth();
                f.spec(&Kind {
                    w: (w, w),
                    ..kind::BOOTH_BENCH
                })
            };
            self.around(t, &bench, 2, false);
        }
        if self.p(0.4) {
            self.pictures(1);
        }
    }

    pub(super) fn spa(&mut self) {
        if self.p(0.6) {
            self.put_wall(&kind::HOT_TUB, Align::End);
        } else {
            self.put_wall_fit(&kind::SAUNA_BENCH, Align::Any, 1.0);
        }
        if self.p(0.4) {
            self.put_wall(&kind::SHOWER, Align::End);
        }
        let n = self.rng.random_range(1..=3);
        for _ in 0..n {
            self.put_on_wall(&kind::TOWEL, Align::Any, 1.0);
        }
        if self.p(0.3) {
            self.put_corner(&kind::PLANT);
        }
    }

    pub(super) fn junk(&mut self) {
        let n = self.rng.random_range(3..=7);
        for _ in 0..n {
            let s = self.spec(&kind::BOXES);
            if self.p(0.5) {
                self.corner(&s);
            } else {
                self.wall(&s, Align::Any);
            }
        }
        if self.p(0.6) {
            self.shelves("shelf", 1, 0.6);
        }
        if self.p(0.4) {
            self.put_wall(&kind::OLD_FURNITURE, Align::Any);
        }
    }

    pub(super) fn other(&mut self) {
        let n = self.rng.random_range(2..=5);
        for _ in 0..n {
            match self.rng.random_range(0..10) {
                0 => {
                    self.put_wall(&kind::OTHER_CABINET, Align::Any);
                }
                1 => {
                    let s = self.shelf("shelf");
                    self.wall(&s, Align::Any);
                }
                2 => {
                    self.seated_table(&kind::TABLE, &kind::CHAIR, 4, false);
                }
                3 => {
                    self.put_wall(&kind::SMALL_SOFA, Align::Center);
                }
                4 => {
                    self.put_corner(&kind::ARMCHAIR);
                }
                5 => {
                    self.desk_with_chair();
                }
                6 => {
                    self.put_corner(&kind::BOXES);
                }
                7 => {
                    self.put_corner(&kind::PLANT);
                }
                8 => {
                    self.put_wall(&kind::PIANO, Align::Any);
                }
                _ => {
                    self.put_wall(&kind::EXERCISE_BIKE, Align::Any);
                }
            }
        }
    }
}
