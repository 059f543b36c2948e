//! The ogee run: particles and walls for the chosen wall treatment, the
//! inflow buffer and outflow, the time loop with steady-state detection, and
//! the metrics and figures of docs/method.md §9 and docs/method.md §6.3.

use serde::{Deserialize, Serialize};

use super::dam_break::main_cluster;
use super::ogee::OgeeConfig;
use super::ogee_attachment::{self as oa, GapStations};
use super::ogee_metrics::{self as om, Profile, Steady, WallStations};
use crate::boundary::curve::PhiGrid;
use crate::boundary::open_boundary::{OpenBoundary, OpenCounts};
use crate::boundary::wall_weight::WallWeight;
use crate::boundary::walls::{self, CurveDomain, DensityCheck};
use crate::boundary::{dummy_layers, staircase, Domain};
use crate::config::{Variant, WallKind};
use crate::diagnostics::Limits;
use crate::kernel::Kernel;
use crate::math::{Real, Vec2, G};
use crate::operators::GradientForm;
use crate::particles::{Kind, Particles};
use crate::run::{drive_until, RunContext, RunError, RunOutput};
use crate::scenes::Scene;
use crate::solver::{Params, Solver, RHO};

/// Everything the builder makes.
pub struct OgeeSetup {
    pub particles: Particles,
    pub domain: CurveDomain,
    pub open: OpenBoundary,
    /// n/n0 one spacing off the wall, §3.5 item 6.
    pub density_check: DensityCheck,
    /// Top of the initial reservoir and the inflow surface (m).
    pub level: Real,
    pub x_in: Real,
    pub wall_weight: Option<WallWeight>,
}

/// Builds the scene for kernel `K` and the variant's wall treatment.
pub fn build<K: Kernel>(c: &OgeeConfig, wall: WallKind, params: &Params) -> OgeeSetup {
    let l0 = c.l0();
    let hd = c.hd;
    let p_floor = -c.p_over_hd * hd;
    let re_max = params.radii.re_max();
    let nd = dummy_layers(re_max / l0);
    let x_face = c.x_face();
    // The fluid lattice is aligned with the floor and the upstream face:
    // x = x_face - (i + 1/2) l0, y = -P + (j + 1/2) l0; x_in lies on a
    // lattice line between two columns.
    let origin = [x_face - 0.5 * l0, p_floor + 0.5 * l0];
    let x_in = x_face - ((x_face - c.x_in_over_hd * hd) / l0).round() * l0;
    let x_out = c.x_out_over_hd * hd;
    let columns = (re_max / l0).ceil() as usize;
    let x_start = x_in - (columns + nd + 2) as Real * l0;
    let x_end = x_out + (nd + 3) as Real * l0;
    let geometry = c.geometry(x_start, x_end);
    let curve = geometry
        .curve()
        .expect("the validated ogee configuration gives a valid curve");
    let rows = ((c.p_over_hd * hd + c.head_guess()) / l0).round() as usize;
    let level = p_floor + rows as Real * l0;
    let lo = [x_start - l0, p_floor - (nd + 3) as Real * l0];
    let hi = [x_end + l0, level.max(0.0) + 3.0 * hd];
    let grid = PhiGrid::new(&curve, lo, hi, 0.25 * l0)
        .expect("the scene's box is a valid grid (positive size)");
    let domain = CurveDomain {
        curve,
        grid,
        bounds: (lo, hi),
    };
    // Boundary particles first, fluid inserted and deleted behind them
    // (the renumbering in cell order, `reorder_interval`, mixes them later;
    // nothing keeps particle indices across steps).
    let mut p = Particles::default();
    let in_box = |q: Vec2| q[0] > x_start + 0.25 * l0 && q[0] < x_end - 0.25 * l0;
    match wall {
        WallKind::Staircase => {
            let i0 = ((origin[0] - lo[0]) / l0).floor() as i64;
            let j0 = ((origin[1] - lo[1]) / l0).floor() as i64;
            let ll = [origin[0] - i0 as Real * l0, origin[1] - j0 as Real * l0];
            let nx = ((hi[0] - ll[0]) / l0).floor() as usize + 1;
            let ny = ((hi[1] - ll[1]) / l0).floor() as usize + 1;
            staircase(&domain, ll, l0, (nx, ny), nd, in_box, &mut p);
        }
        WallKind::Curved => {
            walls::curved_layers(&domain.curve, l0, nd, in_box, &mut p);
        }
        WallKind::WallWeight => {
            walls::curved_layers(&domain.curve, l0, 0, in_box, &mut p);
        }
    }
    let conforming = wall != WallKind::Staircase;
    let wall_weight =
        (wall == WallKind::WallWeight).then(|| WallWeight::build::<K>(&params.radii, l0));
    // The build-time check of §3.5 item 6, on an ideal fluid band along the
    // whole wall between inflow and outflow.
    let band = re_max + 2.0 * l0;
    let check_lattice = walls::lattice(origin, l0, (lo, hi));
    let fluid_layers = (re_max / l0).ceil() as usize + 1;
    let check_fluid =
        walls::fluid_next_to(&domain, l0, &check_lattice, conforming, fluid_layers, |q| {
            q[0] > x_in && q[0] < x_out && domain.phi(q) < band
        });
    let density_check = walls::density_check::<K>(
        &domain,
        &p,
        &check_fluid,
        &params.radii,
        l0,
        wall_weight.as_ref(),
        |q| q[0] > x_in + re_max && q[0] < x_out - re_max,
    );
    // The open boundaries and the initial reservoir, at rest, filled to the
    // level of the inflow surface up to the crest (x <= 0).
    let open = OpenBoundary::new(x_in, x_out, p_floor, rows, columns, l0, c.q, (lo, hi))
        .with_sections(&[0.0, 2.0 * hd]);
    let hydrostatic = |r: Vec2| RHO * G * (level - r[1]).max(0.0);
    open.fill(&mut p, hydrostatic);
    let fluid_lattice = walls::lattice(origin, l0, ([x_in, p_floor], [0.0, level]));
    let fluid = walls::fluid_next_to(&domain, l0, &fluid_lattice, conforming, fluid_layers, |q| {
        q[0] > x_in && q[0] <= 0.0 && q[1] < level
    });
    for r in fluid {
        p.push(r, Kind::Fluid);
    }
    if c.initial_sheet {
        add_sheet(c, &domain.curve, level, x_out - re_max, &mut p);
    }
    for (r, (k, pr)) in p.pos.iter().zip(p.kind.iter().zip(p.pressure.iter_mut())) {
        if *k != Kind::Inflow && r[0] < 0.0 {
            *pr = hydrostatic(*r);
        }
    }
    OgeeSetup {
        particles: p,
        domain,
        open,
        density_check,
        level,
        x_in,
        wall_weight,
    }
}

/// The initial sheet of `OgeeConfig::initial_sheet`: offset layers k = 0,
/// 1, ... at phi = (k + 1/2) l0 over x in (0, x_end), kept where phi is
/// below the free-fall thickness h(y) = q / sqrt(2 g (level - y)) (at
/// least 2 l0) and at least 0.8 l0 from every fluid particle already
/// there, moving along the wall at q / h.
fn add_sheet(
    c: &OgeeConfig,
    curve: &crate::boundary::curve::Curve,
    level: Real,
    x_end: Real,
    p: &mut Particles,
) {
    let l0 = c.l0();
    // The fluid already there near the crest, and the sheet as it grows.
    let mut taken = crate::boundary::walls::PointSet::new(l0);
    for (r, k) in p.pos.iter().zip(&p.kind) {
        if *k == Kind::Fluid && r[0] > -4.0 * l0 {
            taken.insert(*r);
        }
    }
    let thickness = |y: Real| {
        let fall = (level - y).max(l0);
        (c.q / (2.0 * G * fall).sqrt()).max(2.0 * l0)
    };
    for k in 0.. {
        let d = (k as Real + 0.5) * l0;
        let mut any = false;
        for lp in curve.offset_layer(d, l0) {
            let foot = curve.point(lp.s);
            if lp.pos[0] <= 0.0 || lp.pos[0] >= x_end || d > thickness(foot[1]) {
                continue;
            }
            any = true;
            if !taken.near(lp.pos, 0.8 * l0) {
                taken.insert(lp.pos);
                p.push(lp.pos, Kind::Fluid);
                let u = c.q / thickness(foot[1]);
                let t = curve.tangent(lp.s);
                let last = p.len() - 1;
                p.vel[last] = [u * t[0], u * t[1]];
            }
        }
        if !any {
            break;
        }
    }
}

/// The ready solver and what the run reports about its set-up.
pub struct OgeeSolver<K: Kernel, Gr: GradientForm> {
    pub solver: Solver<K, Gr, CurveDomain>,
    pub density_check: DensityCheck,
    pub level: Real,
    pub x_in: Real,
    /// P + H0, the initial drop from the inflow surface to the floor (m).
    pub drop: Real,
    /// U_ref = sqrt(2 g (P + H0)), the free-fall speed at the toe.
    pub u_ref: Real,
}

/// The ogee's metrics (docs/method.md §6.3, §9); `None` (null) where the
/// run did not reach what they need (a steady window, a gap station, a
/// wall-pressure series long enough). Lengths are over Hd where the name
/// says so, discharges in m²/s, pressures p / (rho g Hd).
#[derive(Serialize)]
struct OgeeMetrics {
    q_imposed: Real,
    q_inflow: Real,
    u_in: Real,
    inflow_level_over_hd: Real,
    x_in_over_hd: Real,
    steady: bool,
    steady_time: Option<Real>,
    average_from: Option<Real>,
    average_to: Option<Real>,
    head_over_hd: Option<Real>,
    /// C = q / H^1.5 (the headline).
    discharge_coefficient: Option<Real>,
    head_over_hd_se: Option<Real>,
    discharge_coefficient_se: Option<Real>,
    /// C over 2/3 sqrt(2 g).
    cd: Option<Real>,
    q_section_x0: Option<Real>,
    q_section_x2hd: Option<Real>,
    q_inflow_window: Option<Real>,
    /// The larger relative difference of the two section discharges from q.
    mass_balance_error: Option<Real>,
    open_boundary: OpenCounts,
    inserted: usize,
    deleted: usize,
    lost: usize,
    density_check: DensityCheck,
    wall_pressure_roughness: Option<Real>,
    crest_pressure_min: Option<Real>,
    crest_pressure_min_x: Option<Real>,
    separation_gap_max_l0: Option<Real>,
    separation_gap_max_x: Option<Real>,
    attached: Option<bool>,
    sheet_density_min: Option<Real>,
    sheet_density_min_x: Option<Real>,
    /// Against `--reference` only (absent without one).
    #[serde(skip_serializing_if = "Option::is_none")]
    profile_rmse_hd: Option<Option<Real>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    straight_face_max_err_hd: Option<Option<Real>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    straight_face_mean_err_hd: Option<Option<Real>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    reference_points_used: Option<usize>,
    profile_bins: usize,
}

/// Builds the ogee solver for kernel `K`, gradient `Gr` and the variant.
pub fn solver<K: Kernel, Gr: GradientForm>(c: &OgeeConfig, variant: &Variant) -> OgeeSolver<K, Gr> {
    let l0 = c.l0();
    let p_floor = -c.p_over_hd * c.hd;
    let drop = c.p_over_hd * c.hd + c.head_guess();
    let u_ref = (2.0 * G * drop).sqrt();
    let params = Params::new::<K>(variant, l0, c.t_ramp, u_ref);
    let setup = build::<K>(c, variant.wall, &params);
    let u_in = setup.open.u_in;
    let fluid0 = (setup.particles.count(Kind::Fluid) + setup.particles.count(Kind::Inflow)) as Real;
    // E_av [PROJ]: every particle that is or will be in the flow falling
    // from the inflow surface to the floor, a generous bound.
    let mass = RHO * l0 * l0 * fluid0 + RHO * c.q * c.t_end;
    let limits = Limits {
        u_cap: 3.0 * (2.0 * G * (setup.level - p_floor)).sqrt() + u_in,
        e_available: mass * G * (setup.level - p_floor),
        l0,
        fixed_dt: variant.dt.is_some(),
    };
    let mut solver: Solver<K, Gr, CurveDomain> =
        Solver::new(setup.particles, params, setup.domain, limits);
    if let Some(ww) = setup.wall_weight {
        solver.set_wall_weight(ww);
    }
    solver.open = Some(setup.open);
    OgeeSolver {
        solver,
        density_check: setup.density_check,
        level: setup.level,
        x_in: setup.x_in,
        drop,
        u_ref,
    }
}

/// The x/Hd range of the free-surface profile (and so of a `--reference`
/// profile's points that count).
pub const PROFILE_RANGE_HD: (f64, f64) = (-4.0, 8.0);

/// What the ogee accumulates as it goes (a checkpoint holds it): the
/// profile, wall-pressure and gap averages, the steady-state detector, the
/// snapshots, and the crossings at the last sample (for the section
/// discharges of the series).
#[derive(Serialize, Deserialize)]
struct OgeeState {
    profile: Profile,
    wall_avg: om::WallAverage,
    gaps: GapStations,
    steady: Steady,
    snaps: Vec<om::Snapshot>,
    last_cross: [i64; 2],
    last_t: Real,
}

pub(super) fn run<K: Kernel, Gr: GradientForm>(
    c: &OgeeConfig,
    ctx: RunContext,
) -> Result<RunOutput, RunError> {
    let l0 = c.l0();
    let hd = c.hd;
    let reference = ctx.reference.map(|r| r.to_vec());
    let built = solver::<K, Gr>(c, ctx.variant);
    let (density_check, level, x_in, drop, u_ref) = (
        built.density_check,
        built.level,
        built.x_in,
        built.drop,
        built.u_ref,
    );
    let mut solver = built.solver;
    let u_in = solver.open.as_ref().map_or(0.0, |o| o.u_in);
    let q = solver.open.as_ref().map_or(c.q, |o| o.q());
    let (lo, hi) = PROFILE_RANGE_HD;
    let n0 = solver.params.radii.n.n0;
    let stations = WallStations::new(&solver.domain.curve, c, l0);
    // Separation gap over the crest and the face, x/Hd in [0, 3.27] (the toe).
    let toe = c.geometry(-10.0 * hd, 10.0 * hd).toe();
    let state = OgeeState {
        profile: Profile::new(lo * hd, hi * hd, l0),
        wall_avg: stations.accumulator(),
        gaps: GapStations::new(&solver.domain.curve, [0.0, 0.0], toe, hd, l0, 5.0 * hd),
        steady: Steady::new(c, q),
        snaps: Vec::new(),
        last_cross: [0; 2],
        last_t: 0.0,
    };
    let mut targets = c.snapshot_times.clone();
    targets.sort_by(f64::total_cmp);
    let columns = [
        "head_over_hd",
        "q_x0",
        "q_x2hd",
        "fluid",
        "inserted",
        "deleted",
    ];
    let (mut out, st) = drive_until(
        &mut solver,
        c.t_end,
        c.sample_interval,
        &columns,
        ctx,
        state,
        |s, st| {
            let OgeeState {
                profile,
                wall_avg,
                gaps,
                steady,
                snaps,
                last_cross,
                last_t,
            } = st;
            let p = &s.particles;
            let cluster = main_cluster(&p.pos, &p.kind, &s.nbr, 1.5 * l0);
            let prof = profile.measure(p, &cluster, l0);
            let head = prof[0];
            let ob = s.open.as_ref().expect("the ogee has open boundaries");
            let dt = (s.t - *last_t).max(1e-12);
            let dq = |k: usize| (ob.crossings[k] - last_cross[k]) as Real * l0 * l0 / dt;
            let (q0, q2) = (dq(0), dq(1));
            *last_cross = [ob.crossings[0], ob.crossings[1]];
            *last_t = s.t;
            let fluid = p.count(Kind::Fluid);
            steady.sample(s.t, head, &ob.crossings, ob.counts.converted, fluid, l0);
            if steady.averaging() {
                profile.accumulate(&prof);
                wall_avg.add(&stations.measure(p, &s.domain.curve, l0));
                gaps.add(&gaps.measure(&p.pos, &p.kind));
                gaps.add_density(&p.pos, &p.kind, &p.n, n0);
            }
            while snaps.len() < targets.len() && s.t >= targets[snaps.len()] {
                snaps.push(om::Snapshot::capture(s.t, p));
            }
            vec![
                head / hd,
                q0,
                q2,
                p.count(Kind::Fluid) as Real,
                ob.counts.inserted as Real,
                ob.counts.deleted as Real,
            ]
        },
        |s, st| st.steady.done(s.t),
    )?;
    let OgeeState {
        profile,
        wall_avg,
        gaps,
        steady,
        mut snaps,
        ..
    } = st;
    snaps.push(om::Snapshot::capture(solver.t, &solver.particles));
    let ob = solver.open.as_ref().expect("the ogee has open boundaries");
    // The profile in units of Hd, as docs/method.md §9 reports it.
    let avg_profile: Vec<(Real, Real)> = profile
        .average()
        .into_iter()
        .map(|(x, y)| (x / hd, y / hd))
        .collect();
    let window = steady.result(&ob.crossings, ob.counts.converted, l0);
    let head = window.head;
    let c_dis = head.filter(|h| *h > 0.0).map(|h| q / h.powf(1.5));
    // Sampling error of the window means (batch means, docs/method.md §9):
    // C = q H^-1.5, so SE(C) = 1.5 C SE(H) / H.
    let head_se = window.head_se;
    let c_se = match (c_dis, head, head_se) {
        (Some(c), Some(h), Some(s)) => Some(1.5 * c * s / h),
        _ => None,
    };
    let mass_balance_error = window
        .q_sections
        .iter()
        .map(|qs| qs.map(|v| (v - q).abs() / q))
        .try_fold(0.0f64, |a, e| e.map(|e| a.max(e)));
    let wall_p = wall_avg.average();
    let crest_min = oa::pressure_min(&wall_p, -0.3, 2.09);
    let gap = gaps.result();
    let sheet = gaps.density_min();
    let against = reference
        .as_ref()
        .map(|r| om::profile_error(&avg_profile, r));
    let metrics = OgeeMetrics {
        q_imposed: c.q,
        q_inflow: q,
        u_in,
        inflow_level_over_hd: level / hd,
        x_in_over_hd: x_in / hd,
        steady: window.steady,
        steady_time: window.steady_time,
        average_from: window.from,
        average_to: window.to,
        head_over_hd: head.map(|h| h / hd),
        discharge_coefficient: c_dis,
        head_over_hd_se: head_se.map(|s| s / hd),
        discharge_coefficient_se: c_se,
        cd: c_dis.map(|c| c / (2.0 / 3.0 * (2.0 * G).sqrt())),
        q_section_x0: window.q_sections[0],
        q_section_x2hd: window.q_sections[1],
        q_inflow_window: window.q_inflow,
        mass_balance_error,
        open_boundary: ob.counts,
        inserted: ob.counts.inserted,
        deleted: ob.counts.deleted,
        lost: ob.counts.lost,
        density_check,
        wall_pressure_roughness: om::roughness(&wall_p, 5),
        crest_pressure_min: crest_min.map(|v| v.0),
        crest_pressure_min_x: crest_min.map(|v| v.1),
        separation_gap_max_l0: gap.map(|g| g.max_l0),
        separation_gap_max_x: gap.map(|g| g.x_over_hd),
        attached: gap.map(|g| g.attached),
        sheet_density_min: sheet.map(|v| v.0),
        sheet_density_min_x: sheet.map(|v| v.1),
        profile_rmse_hd: against.as_ref().map(|e| e.rmse),
        straight_face_max_err_hd: against.as_ref().map(|e| e.face_max),
        straight_face_mean_err_hd: against.as_ref().map(|e| e.face_mean),
        reference_points_used: against.as_ref().map(|e| e.points),
        profile_bins: avg_profile.len(),
    };
    out.scene_metrics = crate::run::metric_map(&metrics);
    let outline = om::outline(&solver.domain.curve, hd, -4.5 * hd, 8.5 * hd);
    out.files.push((
        "free_surface.csv".into(),
        om::xy_csv("x_over_hd,y_over_hd", &avg_profile),
    ));
    out.files.push((
        "wall_pressure.csv".into(),
        om::xy_csv("x_over_hd,p_over_rho_g_hd", &wall_p),
    ));
    out.files.push((
        "separation_gap.csv".into(),
        om::xy_csv("x_over_hd,gap_over_l0", &gaps.average()),
    ));
    let density = gaps.density_average();
    out.files.push((
        "sheet_density.csv".into(),
        om::xy_csv("x_over_hd,n_over_n0", &density),
    ));
    out.figures.push((
        "free_surface.svg".into(),
        om::profile_figure(&avg_profile, &outline, reference.as_deref(), &window),
    ));
    out.figures.push((
        "wall_pressure.svg".into(),
        om::wall_pressure_figure(&wall_p),
    ));
    out.figures.push((
        "sheet_density.svg".into(),
        om::sheet_density_figure(&density),
    ));
    for s in &snaps {
        out.figures.extend(s.figures(drop, u_ref));
    }
    Ok(out)
}
