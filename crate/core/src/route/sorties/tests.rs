use super::*;
use crate::route::legs::check_safety;
use crate::safety::SafeWater;
use crate::testutil;
use proptest::prelude::*;

/// 1.2 km square, 20 m deep, with an island block west of the lines
/// (x 100–150 m, y 400–800 m from the south-west corner) that the routes
/// to a launch point on the west edge have to go round.
fn model() -> DepthModel {
    testutil::model(240, 240, 5.0, |x, y| {
        if (100.0..150.0).contains(&x) && (400.0..800.0).contains(&y) {
            f32::NAN
        } else {
            20.0
        }
    })
}

/// Local coordinates of a point `[e, n]` metres from the south-west corner.
fn at(d: &DepthModel, e: f64, n: f64) -> [f64; 2] {
    let c = d.cell_centre(0, d.height - 1);
    [c[0] - 2.5 + e, c[1] - 2.5 + n]
}

fn legcfg() -> LegConfig {
    LegConfig {
        survey_speed_ms: 2.0,
        transit_speed_ms: 2.0,
        resolution_m: 0.25,
        ping_rate_max_hz: 50.0,
        sound_speed_ms: 1500.0,
        draft_m: 0.0,
        tide_m: 0.0,
        max_leg_m: None,
    }
}

/// `n` east-west lines `len` m long, `sp` m apart from y = 100 m, sailed
/// back and forth with straight transit joins; each line with a 10 m
/// run-in when `runs`.
fn lawnmower(d: &DepthModel, n: usize, len: f64, sp: f64, runs: bool) -> Vec<Leg> {
    let mut path = Path::default();
    for i in 0..n {
        let y = 100.0 + i as f64 * sp;
        let (x0, x1) = if i % 2 == 0 {
            (200.0, 200.0 + len)
        } else {
            (200.0 + len, 200.0)
        };
        let a = at(d, x0, y);
        if let Some(prev) = path.runs.last().and_then(|r| r.points.last().copied()) {
            path.runs
                .push(Run::not_logging(vec![prev, a], 120.0, LegKind::Transit));
        }
        let mut start = a;
        if runs {
            let dir = if x1 > x0 { 1.0 } else { -1.0 };
            let b = at(d, x0 + 10.0 * dir, y);
            path.runs
                .push(Run::not_logging(vec![a, b], 120.0, LegKind::RunIn));
            start = b;
        }
        path.runs.push(Run {
            points: vec![start, at(d, x1, y)],
            region: Some(0),
            aperture_deg: 120.0,
            logging: true,
            kind: LegKind::Survey,
        });
    }
    legs::build(&path, Planner::Bf, d, &legcfg())
}

fn cfg(d: &DepthModel, endurance_min: Option<f64>, vessels: usize) -> SortieConfig {
    SortieConfig {
        endurance_min,
        endurance_km: None,
        reserve_pct: 20.0,
        vessels,
        launches: vec![at(d, 20.0, 600.0)],
        transit_speed_ms: 2.0,
    }
}

fn run(d: &DepthModel, legs: &[Leg], c: &SortieConfig) -> Result<Split, SortieError> {
    let router = Router::on(SafeWater::new(d, 0.0, 0.0, Vec::new(), 0.0));
    split(legs, c, &router, d, &legcfg(), Planner::Bf)
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// Every sortie within its budget, starting and ending at its vessel's
/// launch point, its legs one continuous track; the report's figures are
/// the legs' sums.
fn check_sorties(d: &DepthModel, s: &Split, c: &SortieConfig) {
    let mut by: std::collections::BTreeMap<SortieTag, Vec<&Leg>> = Default::default();
    for l in &s.legs {
        by.entry(l.sortie.expect("every leg tagged"))
            .or_default()
            .push(l);
    }
    let mut n = 0;
    for (tag, ls) in &by {
        n += 1;
        let launch = d.to_projected(c.launch(tag.vessel as usize - 1));
        let first = ls[0].points_proj[0];
        let last = *ls.last().unwrap().points_proj.last().unwrap();
        assert!(dist(first, launch) < 1e-6, "{tag:?} starts at {first:?}");
        assert!(dist(last, launch) < 1e-6, "{tag:?} ends at {last:?}");
        for w in ls.windows(2) {
            let gap = dist(*w[0].points_proj.last().unwrap(), w[1].points_proj[0]);
            assert!(gap < 1e-3, "{tag:?}: {gap} m between legs");
        }
        let (t, m) = (
            ls.iter().map(|l| l.duration_s).sum::<f64>(),
            ls.iter().map(|l| l.length_m).sum::<f64>(),
        );
        assert!(
            t <= c.budget_s() + 1e-6,
            "{tag:?}: {t} s > {}",
            c.budget_s()
        );
        assert!(m <= c.budget_m() + 1e-6, "{tag:?}: {m} m");
        let v = &s.report.vessels[tag.vessel as usize - 1];
        let info = &v.sorties[tag.sortie as usize - 1];
        assert!((info.duration_s - t).abs() < 1e-6);
        assert_eq!(info.legs, ls.len());
    }
    assert_eq!(n, s.report.sorties);
    // Ids 1..n along the legs, grouped by vessel then sortie.
    for (i, l) in s.legs.iter().enumerate() {
        assert_eq!(l.leg_id as usize, i + 1);
    }
    let tags: Vec<SortieTag> = s.legs.iter().map(|l| l.sortie.unwrap()).collect();
    assert!(tags.windows(2).all(|w| w[0] <= w[1]));
}

/// The survey legs of the split are the plan's (points and kind), each
/// exactly once: none lost, none duplicated; a leg that follows another
/// with no transit between them follows it in the plan too (the pieces
/// are kept whole; a fleet's sectors sail their pieces in their own
/// order).
fn check_no_leg_lost(plan: &[Leg], s: &Split) {
    let key = |l: &Leg| (l.kind, l.points_proj.clone());
    let work: Vec<_> = plan
        .iter()
        .filter(|l| l.kind != LegKind::Transit)
        .map(key)
        .collect();
    let rank = |l: &Leg| {
        let k = key(l);
        let i = work.iter().position(|w| *w == k);
        i.unwrap_or_else(|| panic!("leg {} is not the plan's", l.leg_id))
    };
    let mut seen = vec![false; work.len()];
    let mut last: Option<usize> = None;
    for l in &s.legs {
        if l.kind == LegKind::Transit {
            last = None;
            continue;
        }
        let i = rank(l);
        assert!(!seen[i], "plan leg {i} twice");
        seen[i] = true;
        if let Some(j) = last {
            assert_eq!(i, j + 1, "plan leg {i} straight after {j}");
        }
        last = Some(i);
    }
    assert!(seen.iter().all(|&x| x), "legs lost");
}

/// A plan whose tour alternates between a western and an eastern block of
/// lines, shared by two vessels from a launch point between them: each
/// vessel takes one block (sectors around the launch point), where parts
/// contiguous in the tour would give each vessel lines in both.
#[test]
fn a_fleet_from_one_launch_point_takes_sectors_that_do_not_overlap() {
    let d = model();
    let mut path = Path::default();
    for i in 0..12 {
        let y = 300.0 + (i / 2) as f64 * 60.0;
        let (x0, x1) = if i % 2 == 0 {
            (250.0, 550.0)
        } else {
            (700.0, 1000.0)
        };
        let a = at(&d, x0, y);
        if let Some(prev) = path.runs.last().and_then(|r| r.points.last().copied()) {
            path.runs
                .push(Run::not_logging(vec![prev, a], 120.0, LegKind::Transit));
        }
        path.runs.push(Run {
            points: vec![a, at(&d, x1, y)],
            region: Some(0),
            aperture_deg: 120.0,
            logging: true,
            kind: LegKind::Survey,
        });
    }
    let plan = legs::build(&path, Planner::Bf, &d, &legcfg());
    let mut c = cfg(&d, Some(60.0), 2);
    c.launches = vec![at(&d, 625.0, 20.0)];
    let s = run(&d, &plan, &c).unwrap();
    check_sorties(&d, &s, &c);
    check_no_leg_lost(&plan, &s);
    let span = |v: u32| {
        let xs = s
            .legs
            .iter()
            .filter(|l| l.logging && l.sortie.is_some_and(|t| t.vessel == v))
            .flat_map(|l| l.points_proj.iter().map(|p| d.to_local(p[0], p[1])[0]));
        xs.fold((f64::MAX, f64::MIN), |(lo, hi), x| (lo.min(x), hi.max(x)))
    };
    let (a, b) = (span(1), span(2));
    assert!(
        a.1 < b.0 || b.1 < a.0,
        "vessel 1 spans x {a:?}, vessel 2 {b:?}"
    );
    let per = s.report.total_s / 2.0;
    assert!(
        s.report.makespan_s <= 1.15 * per,
        "makespan {} vs {per}",
        s.report.makespan_s
    );
}

#[test]
fn one_sortie_when_the_endurance_holds_the_whole_plan() {
    let d = model();
    let plan = lawnmower(&d, 6, 800.0, 40.0, false);
    let c = cfg(&d, Some(1000.0), 1);
    let s = run(&d, &plan, &c).unwrap();
    assert_eq!(s.report.sorties, 1);
    check_sorties(&d, &s, &c);
    check_no_leg_lost(&plan, &s);
    // The plan's own transits are kept: only the trips out and back added.
    let added = s.legs.len() - plan.len();
    assert!(added >= 2, "{added}");
}

#[test]
fn short_endurance_gives_more_sorties_each_within_budget() {
    let d = model();
    let plan = lawnmower(&d, 20, 800.0, 40.0, true);
    // 20 lines of 400 s: 40 min sorties (32 usable) hold a few lines.
    let c = cfg(&d, Some(40.0), 1);
    let s = run(&d, &plan, &c).unwrap();
    assert!(s.report.sorties >= 5, "{}", s.report.sorties);
    check_sorties(&d, &s, &c);
    check_no_leg_lost(&plan, &s);
    let router = Router::on(SafeWater::new(&d, 0.0, 0.0, Vec::new(), 0.0));
    check_safety(router.safe_water(), &s.legs).unwrap();
    assert!(s.report.transit_share > 0.0 && s.report.transit_share < 1.0);
}

#[test]
fn the_return_trip_goes_round_the_island() {
    let d = model();
    // 13 lines, the last ending at (500, 580) m: straight back to the
    // launch point at (20, 600) m would cross the island.
    let plan = lawnmower(&d, 13, 300.0, 40.0, false);
    let c = cfg(&d, Some(600.0), 1);
    let s = run(&d, &plan, &c).unwrap();
    assert_eq!(s.report.sorties, 1);
    check_sorties(&d, &s, &c);
    let back = s.legs.last().unwrap();
    assert_eq!(back.kind, LegKind::Transit);
    assert!(back.points_proj.len() > 2, "{:?}", back.points_proj);
    let router = Router::on(SafeWater::new(&d, 0.0, 0.0, Vec::new(), 0.0));
    assert!(!router.clear(at(&d, 500.0, 580.0), at(&d, 20.0, 600.0)));
    check_safety(router.safe_water(), &s.legs).unwrap();
}

#[test]
fn a_leg_longer_than_a_sortie_is_cut_and_said_where() {
    let d = model();
    let plan = lawnmower(&d, 1, 900.0, 0.0, false);
    // From a launch point beside its middle: out 450 m, 900 m of line,
    // back 450 m = 900 s; 10 min less 20 % = 480 s holds half of it.
    let mut c = cfg(&d, Some(10.0), 1);
    c.launches = vec![at(&d, 650.0, 50.0)];
    let s = run(&d, &plan, &c).unwrap();
    assert_eq!(s.report.cut_legs, 1);
    assert!(s.report.sorties >= 2);
    assert!(s.warnings[0].contains("leg 1") && s.warnings[0].contains("cut into"));
    check_sorties(&d, &s, &c);
    let survey: f64 = s
        .legs
        .iter()
        .filter(|l| l.logging)
        .map(|l| l.length_m)
        .sum();
    assert!((survey - 900.0).abs() < 1e-6, "{survey}");
}

#[test]
fn endurance_shorter_than_the_return_trip_is_refused_with_what_would_work() {
    let d = model();
    let plan = lawnmower(&d, 4, 800.0, 40.0, false);
    let c = cfg(&d, Some(2.0), 1);
    let Err(SortieError::Config(e)) = run(&d, &plan, &c) else {
        panic!("accepted")
    };
    let ConfigError::EnduranceTooShort { need, .. } = e else {
        panic!("{e:?}")
    };
    assert!(need > 2.0, "{need}");
    // What the message says works does.
    let c = cfg(&d, Some(need.ceil() * 1.25), 1);
    run(&d, &plan, &c).unwrap();
}

#[test]
fn a_launch_point_no_route_reaches_is_refused() {
    let d = model();
    let plan = lawnmower(&d, 2, 800.0, 40.0, false);
    let mut c = cfg(&d, Some(60.0), 1);
    c.launches = vec![at(&d, 125.0, 600.0)]; // on the island
    let r = run(&d, &plan, &c);
    assert!(
        matches!(
            r,
            Err(SortieError::Config(ConfigError::Launch {
                unreachable: true,
                ..
            }))
        ),
        "{:?}",
        r.err()
    );
}

#[test]
fn a_fleet_shares_the_work_in_balanced_contiguous_parts() {
    let d = model();
    let plan = lawnmower(&d, 24, 800.0, 40.0, false);
    for vessels in [2, 3, 4] {
        let c = cfg(&d, Some(60.0), vessels);
        let s = run(&d, &plan, &c).unwrap();
        check_sorties(&d, &s, &c);
        check_no_leg_lost(&plan, &s);
        assert_eq!(s.report.vessels.len(), vessels);
        let per = s.report.total_s / vessels as f64;
        assert!(
            s.report.makespan_s <= 1.15 * per,
            "{vessels} vessels: makespan {} vs {per}",
            s.report.makespan_s
        );
    }
}

#[test]
fn a_launch_point_per_vessel() {
    let d = model();
    let plan = lawnmower(&d, 12, 800.0, 40.0, false);
    let mut c = cfg(&d, Some(60.0), 2);
    c.launches = vec![at(&d, 20.0, 100.0), at(&d, 1180.0, 1100.0)];
    let s = run(&d, &plan, &c).unwrap();
    check_sorties(&d, &s, &c);
    check_no_leg_lost(&plan, &s);
    assert_eq!(s.report.vessels[1].launch, d.to_projected(c.launches[1]));
    assert_eq!(s.report.parts, FleetParts::PlanOrder);
}

#[test]
fn without_endurance_a_fleet_sails_one_sortie_each() {
    let d = model();
    let plan = lawnmower(&d, 9, 800.0, 40.0, false);
    let c = cfg(&d, None, 3);
    let s = run(&d, &plan, &c).unwrap();
    assert_eq!(s.report.sorties, 3);
    check_sorties(&d, &s, &c);
    check_no_leg_lost(&plan, &s);
}

/// The bisection of a fleet's parts: more vessels than items gives one
/// item a part (the property test's one-line plan for four vessels once
/// asked it for an empty part and sliced out of range); otherwise each
/// vessel at least one item, and the longest part least.
#[test]
fn bisected_parts_are_balanced_and_never_empty() {
    let time = |_v: usize, lo: usize, hi: usize| (hi - lo) as f64;
    assert_eq!(bisect_parts(2, 4, 2.0, &time), vec![0, 1]);
    assert_eq!(bisect_parts(1, 3, 1.0, &time), vec![0]);
    assert_eq!(bisect_parts(9, 3, 9.0, &time), vec![0, 3, 6]);
    // One heavy item: it gets a vessel to itself.
    let heavy =
        |_v: usize, lo: usize, hi: usize| (lo..hi).map(|i| if i == 0 { 10.0 } else { 1.0 }).sum();
    assert_eq!(bisect_parts(6, 2, 15.0, &heavy), vec![0, 1]);
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 48,
        failure_persistence: None,
        rng_seed: proptest::test_runner::RngSeed::Fixed(16),
        ..ProptestConfig::default()
    })]

    /// Any plan, endurance, reserve, fleet and launch point: every sortie
    /// within the budget, from and back to its launch point, continuous;
    /// the work legs exactly once, each piece whole.
    #[test]
    fn budget_held_and_no_leg_lost_or_duplicated(
        n in 1usize..14,
        len in 50.0f64..900.0,
        sp in 20.0f64..70.0,
        runs in any::<bool>(),
        endurance in 12.0f64..240.0,
        reserve in 0.0f64..50.0,
        vessels in 1usize..5,
        km in proptest::option::of(2.0f64..10.0),
        launch_n in 20.0f64..1180.0,
    ) {
        let d = model();
        let plan = lawnmower(&d, n, len, sp, runs);
        let mut c = cfg(&d, Some(endurance), vessels);
        c.reserve_pct = reserve;
        c.endurance_km = km;
        c.launches = vec![at(&d, 20.0, launch_n)];
        match run(&d, &plan, &c) {
            Ok(s) => {
                check_sorties(&d, &s, &c);
                if s.report.cut_legs == 0 {
                    check_no_leg_lost(&plan, &s);
                }
                let work = |ls: &[Leg]| ls.iter().filter(|l| l.logging).map(|l| l.length_m).sum::<f64>();
                prop_assert!((work(&plan) - work(&s.legs)).abs() < 1e-6);
            }
            Err(SortieError::Config(ConfigError::EnduranceTooShort { .. })) => {}
            Err(e) => prop_assert!(false, "{e:?}"),
        }
    }
}
