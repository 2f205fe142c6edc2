#include "app/esys_export.h"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "app/output.h"
#include "app/plot.h"
#include "app/study.h"
#include "app/subprocess.h"
#include "lab/experiment.h"
#include "lab/format.h"
#include "lab/input_file.h"
#include "lab/measured_curve.h"
#include "lab/metrics.h"
#include "lab/platen_test.h"
#include "lab/specimen_block.h"

namespace bpm2d {

namespace {

/// The ESyS side: reads model.json and specimen.geo beside it, builds the model, loads it between
/// the platens at the platen velocity (ramped as bpm2d ramps it), and writes esys_series.csv with
/// bpm2d's sample definitions (axial strain from the platens' gap, lateral strain from the same
/// gauge particles, stress = mean platen force x force_to_stress) and the intact bonds. Stops as
/// bpm2d's test stops: below stop_fraction of the peak after it, or at max_axial_strain.
constexpr const char* kDriver = R"PY(# Written by `bpm2d export --engine esys`; run in this folder's parent as
#   mpirun --allow-run-as-root --oversubscribe -np WORKERS+1 esysparticle DIR/bpm2d_esys.py
# (ESyS-Particle 2.3.5: the master process busy-waits, so WORKERS+1 processes give WORKERS workers).
# With "--rest STEPS" it only holds the specimen between the still platens for STEPS steps and
# writes rest.json (how far the particles moved): an exported specimen must stay at rest. With
# "--time STEPS" it times STEPS loading steps alone (timing.json). "--workers N" overrides the
# exported worker count.
import json, math, os, sys, time
from esys.lsm import *
from esys.lsm.util import *

here = os.path.dirname(os.path.abspath(sys.argv[0]))
M = json.load(open(os.path.join(here, "model.json")))
if "--workers" in sys.argv:
    M["workers"] = int(sys.argv[sys.argv.index("--workers") + 1])
sim = LsmMpi(numWorkerProcesses=M["workers"], mpiDimList=[M["workers"], 1, 1])
rmin, rmax = M["rmin"], M["rmax"]
sim.initNeighbourSearch(particleType="RotSphere", gridSpacing=2.5 * 2.0 * rmax, verletDist=0.2 * rmin)
sim.force2dComputations(True)
sim.setTimeStepSize(M["dt"])
sim.setNumTimeSteps(M["max_steps"])
x0, x1, y0, y1 = M["domain"]
pad = 4.0 * rmax
sim.setSpatialDomain(BoundingBox(Vec3(x0 - pad, y0 - pad, -pad), Vec3(x1 + pad, y1 + pad, pad)))
sim.readGeometry(os.path.join(here, "specimen.geo"))
for tag, density in enumerate(M["tag_density"]):
    if density > 0.0:
        sim.setParticleDensity(tag, 3, density)
groups = []
for g in M["bond_groups"]:
    name = "bonds%d" % g["tag"]
    sim.createInteractionGroup(RotBondPrms(name, g["kr"], g["ks"], g["kt"], g["kb"], g["fn_max"], g["fs_max"],
                                           g["mt_max"], g["mb_max"], g["tag"], False))
    groups.append(name)
# No exclusion: a bonded pair's linear contact acts beside its bond, as in the parallel-bond model.
# Tags: bit 0 the material (matrix, clump), bit 1 the band's parity between joint planes.
for c in M["contact_groups"]:
    sim.createInteractionGroupTagged(RotFrictionPrms("contacts%d_%d" % (c["tag1"], c["tag2"]), c["kn"], c["mu"],
                                                     c["mu"], c["ks"], False), c["tag1"], 3, c["tag2"], 3)
p = M["platens"]
sim.createWall("bottom", Vec3(0.0, p["bottom_y"], 0.0), Vec3(0.0, 1.0, 0.0))
sim.createWall("top", Vec3(0.0, p["top_y"], 0.0), Vec3(0.0, -1.0, 0.0))
sim.createInteractionGroup(NRotElasticWallPrms("bottom_repel", "bottom", p["kn"]))
sim.createInteractionGroup(NRotElasticWallPrms("top_repel", "top", p["kn"]))
sim.createInteractionGroup(LocalDampingPrms("damping", M["damping"]))
sim.createInteractionGroup(RotLocalDampingPrms("rot_damping", M["damping"]))
record = M["record_every"]
left, right = set(M["gauge_left"]), set(M["gauge_right"])

def gauge_width():
    xl, xr, nl, nr = 0.0, 0.0, 0, 0
    for q in sim.getParticleList():
        i = q.getId()
        if i in left:
            xl += q.getPosn()[0]; nl += 1
        elif i in right:
            xr += q.getPosn()[0]; nr += 1
    return xr / max(nr, 1) - xl / max(nl, 1)

def dump(name, obj):  # written to a temporary name and renamed, as bpm2d writes its outputs
    json.dump(obj, open(os.path.join(here, name + ".tmp"), "w"))
    os.replace(os.path.join(here, name + ".tmp"), os.path.join(here, name))

def hold_at_rest(steps):
    # The specimen at rest: the platens still, for the steps asked; how far the particles moved.
    start = {q.getId(): q.getPosn() for q in sim.getParticleList()}
    for i in range(steps):
        sim.runTimeStep()
    moved = [math.hypot(q.getPosn()[0] - start[q.getId()][0], q.getPosn()[1] - start[q.getId()][1])
             for q in sim.getParticleList()]
    force = 0.5 * (abs(sim.getWallForce("top")[1]) + abs(sim.getWallForce("bottom")[1]))
    dump("rest.json", {"steps": steps, "largest_displacement_over_rmin": max(moved) / rmin,
                       "mean_displacement_over_rmin": sum(moved) / len(moved) / rmin,
                       "platen_stress_MPa": force * M["force_to_stress"] / 1e6})

def time_steps(steps):
    # Loading steps timed alone (no samples, no savers): the scaling table's seconds per step.
    dt, v, ramp = M["dt"], M["platen_velocity"], M["ramp_time"]
    t0 = time.time()
    for step in range(steps):
        f = min(1.0, step * dt / ramp) if ramp > 0.0 else 1.0
        sim.moveWallBy("bottom", Vec3(0.0, v * f * dt, 0.0))
        sim.moveWallBy("top", Vec3(0.0, -v * f * dt, 0.0))
        sim.runTimeStep()
    wall = time.time() - t0
    dump("timing.json", {"steps": steps, "wall_seconds": wall, "seconds_per_step": wall / steps,
                         "particles": M["particles"], "workers": M["workers"]})

def load():
    for name in groups:
        sim.createFieldSaver(InteractionScalarFieldSaverPrms(name, "count", os.path.join(here, name + ".dat"),
                                                             "SUM", 0, M["max_steps"], record))
    out = open(os.path.join(here, "esys_series.csv.tmp"), "w")
    out.write("step,time_s,axial_strain,lateral_strain,axial_stress_MPa,platen_force_N_per_m\n")
    dt, v, ramp = M["dt"], M["platen_velocity"], M["ramp_time"]
    h0, w0 = M["h0"], M["gauge_width0"]
    peak, stop = 0.0, ""
    t0 = time.time()
    step = 0
    while step < M["max_steps"]:
        t = step * dt
        f = min(1.0, t / ramp) if ramp > 0.0 else 1.0
        sim.moveWallBy("bottom", Vec3(0.0, v * f * dt, 0.0))
        sim.moveWallBy("top", Vec3(0.0, -v * f * dt, 0.0))
        sim.runTimeStep()
        step += 1
        if step % record:
            continue
        gap = sim.getWallPosition("top")[1] - sim.getWallPosition("bottom")[1]
        axial = (h0 - gap) / h0
        lateral = -(gauge_width() - w0) / w0
        force = 0.5 * (abs(sim.getWallForce("top")[1]) + abs(sim.getWallForce("bottom")[1]))
        stress = force * M["force_to_stress"]
        out.write("%d,%.17g,%.17g,%.17g,%.17g,%.17g\n" % (step, step * dt, axial, lateral, stress / 1e6, force))
        peak = max(peak, stress)
        if peak > 0.0 and stress < M["stop_fraction"] * peak and axial > M["ramp_strain"]:
            stop = "post-peak"
            break
        if axial >= M["max_axial_strain"]:
            stop = "max axial strain"
            break
    out.close()
    os.replace(os.path.join(here, "esys_series.csv.tmp"), os.path.join(here, "esys_series.csv"))
    dump("esys_run.json", {"steps": step, "stop_reason": stop or "max steps", "wall_seconds": time.time() - t0,
                           "workers": M["workers"]})

if "--rest" in sys.argv:
    hold_at_rest(int(sys.argv[sys.argv.index("--rest") + 1]))
elif "--time" in sys.argv:
    time_steps(int(sys.argv[sys.argv.index("--time") + 1]))
else:
    load()
sim.exit()
)PY";

std::string geometry_text(const World& w, const EsysMapping& m, double x0, double x1, double y0, double y1) {
  std::ostringstream g;
  g.precision(17);
  g << "LSMGeometry 1.2\nBoundingBox " << x0 << " " << y0 << " 0 " << x1 << " " << y1 << " 0\n"
    << "PeriodicBoundaries 0 0 0\nDimension 2D\nBeginParticles\nSimple\n"
    << w.p.size() << "\n";
  for (std::size_t i = 0; i < w.p.size(); ++i)
    g << w.p.x[i].x() << " " << w.p.x[i].y() << " 0 " << w.p.r[i] << " " << i << " " << m.particle_tag[i]
      << "\n";
  g << "EndParticles\nBeginConnect\n" << m.bond_a.size() << "\n";
  for (std::size_t k = 0; k < m.bond_a.size(); ++k)
    g << m.bond_a[k] << " " << m.bond_b[k] << " " << m.bond_tag[k] << "\n";
  g << "EndConnect\n";
  return g.str();
}

}  // namespace

std::vector<std::string> esys_run_argv(const std::filesystem::path& dir, int workers,
                                       const std::vector<std::string>& extra) {
  std::vector<std::string> argv = {
      "mpirun",       "--allow-run-as-root",           "--oversubscribe", "-np", std::to_string(workers + 1),
      "esysparticle", (dir / "bpm2d_esys.py").string()};
  argv.insert(argv.end(), extra.begin(), extra.end());
  return argv;
}

nlohmann::json export_esys(const Scenario& s, const std::filesystem::path& dir,
                           const EsysExportOptions& opt) {
  if (s.test.kind != TestKind::Uniaxial)
    throw ScenarioError(s.source +
                        ": key 'test.kind': only a uniaxial test is exported to ESyS-Particle yet");
  if (opt.workers < 1) throw ScenarioError("export: --workers must be at least 1");
  if (s.test.platen_friction > 0.0)
    throw ScenarioError(s.source +
                        ": key 'test.platen_friction': the ESyS platens are frictionless walls "
                        "(NRotElasticWall); friction at the platens is not exported");
  // What the mapping cannot hold, refused before genesis (map_to_esys checks the World again).
  const char* lacking = s.joints.enabled && s.joints.smooth          ? "smooth joints (joint.smooth)"
                        : s.flat_joint.scope != FlatJointScope::None ? "flat joints (flat_joint.scope)"
                        : s.material.pb_softening > 0.0 || s.clump_material.pb_softening > 0.0 ||
                                s.joint_material.pb_softening > 0.0
                            ? "softening bonds (pb_softening)"
                            : nullptr;
  if (lacking != nullptr)
    throw InputError(s.source + ": cannot export to ESyS-Particle: " + lacking +
                     " have no mapping yet (src/lab/README.md, \"Larger models\")");
  World world;
  build_specimen(world, s);
  if (opt.tiles_x > 1 || opt.tiles_y > 1) world = tiled(world, opt.tiles_x, opt.tiles_y);
  // The platens and gauges exactly as bpm2d's test places them, and its time step.
  const PlatenTestState st = begin_platen_test(world, s.test);
  // ESyS has no density scaling: bpm2d's time step for the true masses, within ESyS's own bound
  // (its particles one by one, a clump's members too).
  world.set_body_scaling(false);
  world.update_dt();
  EsysMapping m;
  try {
    m = map_to_esys(world,
                    EsysMapOptions{opt.stiffness_bins, opt.strength_bins, opt.shear_bins,
                                   s.specimen.bond_gap_ratio, opt.grain_stiffness, s.solver.dt_safety});
  } catch (const EsysMappingError& e) {
    throw InputError(s.source + ": cannot export to ESyS-Particle: " + e.what());
  }
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300, rmin = 1e300, rmax = 0.0;
  for (std::size_t i = 0; i < world.p.size(); ++i) {
    const Vec2 x = world.p.x[i];
    const double r = world.p.r[i];
    x0 = std::min(x0, x.x() - r), x1 = std::max(x1, x.x() + r);
    y0 = std::min(y0, x.y() - r), y1 = std::max(y1, x.y() + r);
    rmin = std::min(rmin, r), rmax = std::max(rmax, r);
  }
  const Wall& bottom = world.walls[static_cast<std::size_t>(st.bottom)];
  const Wall& top = world.walls[static_cast<std::size_t>(st.top)];
  nlohmann::json groups = nlohmann::json::array();
  for (const EsysBondGroup& g : m.groups)
    if (g.bonds > 0)
      groups.push_back({{"tag", g.tag},
                        {"kind", g.kind},
                        {"bonds", g.bonds},
                        {"kr", g.kr},
                        {"ks", g.ks},
                        {"kt", g.kt},
                        {"kb", g.kb},
                        {"fn_max", g.fn_max},
                        {"fs_max", g.fs_max},
                        {"mt_max", g.mt_max},
                        {"mb_max", g.mb_max}});
  nlohmann::json contacts = nlohmann::json::array();
  for (const EsysContactGroup& c : m.contacts)
    contacts.push_back({{"tag1", c.tag1}, {"tag2", c.tag2}, {"kn", c.kn}, {"ks", c.ks}, {"mu", c.mu}});
  const double dt = std::min(world.dt(), m.dt);
  const double max_steps_by_strain = s.test.max_axial_strain * st.h0 / (2.0 * s.test.platen_velocity) / dt;
  nlohmann::json j = {
      {"scenario", s.name},
      {"seed", s.seed},
      {"workers", opt.workers},
      {"particles", world.p.size()},
      {"bonds", m.bond_a.size()},
      {"dt", dt},
      {"dt_bpm2d_unscaled", world.dt()},
      {"dt_esys_bound", m.dt},
      {"max_steps", static_cast<std::int64_t>(max_steps_by_strain) + 2 * s.test.record_every},
      {"record_every", s.test.record_every},
      {"platen_velocity", s.test.platen_velocity},
      {"ramp_time", st.ramp_time},
      {"ramp_strain", s.test.ramp_strain},
      {"stop_fraction", s.test.stop_fraction},
      {"max_axial_strain", s.test.max_axial_strain},
      {"h0", st.h0},
      {"width", st.res.width},
      {"force_to_stress", st.force_to_stress},
      {"gauge_left", st.gauge_left},
      {"gauge_right", st.gauge_right},
      {"gauge_width0", st.gauge_width0},
      {"damping", s.solver.damping},
      {"tag_density", m.tag_density},
      {"rmin", rmin},
      {"rmax", rmax},
      {"domain", {x0, x1, y0 - 0.05 * (y1 - y0), y1 + 0.05 * (y1 - y0)}},
      {"contact_groups", contacts},
      {"platens", {{"bottom_y", bottom.point.y()}, {"top_y", top.point.y()}, {"kn", bottom.kn}}},
      {"bond_groups", groups},
      {"mapping",
       {{"stiffness_bins", opt.stiffness_bins},
        {"strength_bins", opt.strength_bins},
        {"shear_bins", opt.shear_bins},
        {"kr_rms_relative", m.kr_rms},
        {"fn_max_rms_relative", m.fn_max_rms},
        {"fs_max_rms_relative", m.fs_max_rms},
        {"gap_over_bond_radius_rms", m.gap_over_radius_rms},
        {"gap_over_bond_radius_max", m.gap_over_radius_max},
        {"clump_member_bonds", m.clump_bonds},
        {"grain_stiffness_factor", opt.grain_stiffness},
        {"contact_law_mismatches", m.contact_mismatches}}}};
  std::filesystem::create_directories(dir);
  write_file_atomic(dir / "specimen.geo", geometry_text(world, m, x0, x1, y0, y1));
  write_file_atomic(dir / "model.json", j.dump(2) + "\n");
  write_file_atomic(dir / "bpm2d_esys.py", kDriver);
  return j;
}

namespace {

double cell_number(const Table& t, std::size_t r, std::size_t c) {
  double v = 0.0;
  if (c < t.rows[r].size() && parse_number(t.rows[r][c], v)) return v;
  throw InputError(t.source + ":" + std::to_string(t.lines[r]) + ": column " + std::to_string(c + 1) +
                   " is not a number");
}

/// The intact bonds at each record of the bond-count savers (one value a record), summed over
/// the groups.
std::vector<double> intact_bonds(const std::filesystem::path& dir, const nlohmann::json& model) {
  std::vector<double> sum;
  for (const auto& g : model.at("bond_groups")) {
    const std::filesystem::path f = dir / ("bonds" + std::to_string(g.at("tag").get<int>()) + ".dat");
    std::ifstream in(f);
    if (!in) throw InputError(f.string() + ": cannot open (did the ESyS run finish?)");
    std::vector<double> v;
    for (double x; in >> x;) v.push_back(x);
    if (!in.eof())
      throw InputError(f.string() + ": value " + std::to_string(v.size() + 1) + " is not a number");
    if (sum.empty()) sum.assign(v.size(), 0.0);
    for (std::size_t i = 0; i < std::min(v.size(), sum.size()); ++i) sum[i] += v[i];
    sum.resize(std::min(sum.size(), v.size()));
  }
  return sum;
}

}  // namespace

nlohmann::json import_esys_results(const std::filesystem::path& dir, PlatenTestResult* test) {
  nlohmann::json model;
  try {
    model = nlohmann::json::parse(read_input_file(dir / "model.json", "exported model"));
  } catch (const nlohmann::json::exception& e) {
    throw InputError((dir / "model.json").string() + ": not an exported model: " + e.what());
  }
  const Table t = read_table(dir / "esys_series.csv");
  if (t.header.size() != 6 || t.header[0] != "step")
    throw InputError(t.source + ":" + std::to_string(t.header_line) + ": expected the driver's header");
  const std::vector<double> intact = intact_bonds(dir, model);
  const double bonds0 = model.at("bonds").get<double>();
  PlatenTestResult res;
  res.kind = TestKind::Uniaxial;
  res.width = model.at("width").get<double>();
  res.height = model.at("h0").get<double>();
  res.dt = model.at("dt").get<double>();
  const int record = model.at("record_every").get<int>();
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    Sample s;
    s.step = static_cast<std::int64_t>(cell_number(t, r, 0));
    s.time = cell_number(t, r, 1);
    s.axial_strain = cell_number(t, r, 2);
    s.lateral_strain = cell_number(t, r, 3);
    s.axial_stress = cell_number(t, r, 4) * 1e6;
    s.platen_force = cell_number(t, r, 5);
    // The savers record at steps 0, record, 2 record, ...: the entry of this sample's step.
    const std::size_t e = static_cast<std::size_t>(s.step / record);
    if (e < intact.size()) s.cracks_tension = static_cast<std::int64_t>(std::llround(bonds0 - intact[e]));
    res.series.push_back(s);
  }
  res.steps = res.series.empty() ? 0 : res.series.back().step;
  res.metrics = analyze(res.series);
  const Metrics& m = res.metrics;
  nlohmann::json run;
  if (std::ifstream f(dir / "esys_run.json"); f) run = nlohmann::json::parse(f, nullptr, false);
  nlohmann::json j = {
      {"engine", "ESyS-Particle 2.3.5"},
      {"test", "uniaxial"},
      {"particles", model.at("particles")},
      {"bonds_at_start", model.at("bonds")},
      {"bonds_intact_at_end", intact.empty() ? nlohmann::json(nullptr) : nlohmann::json(intact.back())},
      {"time_step_s", res.dt},
      {"steps", res.steps},
      {"youngs_modulus_GPa", m.youngs_modulus / 1e9},
      {"poisson_ratio", m.poisson_ratio},
      {"peak_strength_MPa", m.peak_stress / 1e6},
      {"peak_axial_strain", m.peak_strain},
      {"crack_initiation_MPa", m.crack_initiation / 1e6},
      {"crack_damage_MPa", m.crack_damage / 1e6},
      {"cracks_at_peak", m.cracks_at_peak},
      {"post_peak_drop_seen", m.has_peak},
      {"cracks_by_type_known", false},
      {"note",
       "broken bonds from ESyS's bond counts, all in cracks_tension: ESyS does not say how a bond broke"}};
  if (run.is_object()) j["esys_run"] = run;
  if (model.contains("mapping")) j["mapping"] = model.at("mapping");
  write_file_atomic(dir / "series.csv", series_csv(res));
  write_file_atomic(dir / "summary.json", j.dump(2) + "\n");
  if (test != nullptr) *test = std::move(res);
  return j;
}

namespace {
/// --engine, which both commands take (ESyS-Particle is the one engine yet).
void add_engine_option(CLI::App* cmd, EsysArgs& a) {
  cmd->add_option("--engine", a.engine, "The engine (esys)")->check(CLI::IsMember({"esys"}));
}
}  // namespace

CLI::App* add_export(CLI::App& app, EsysArgs& a) {
  auto* cmd = app.add_subcommand("export",
                                 "A scenario's specimen, after genesis, as a model of another DEM engine "
                                 "(ESyS-Particle: specimen.geo, model.json, bpm2d_esys.py)");
  add_engine_option(cmd, a);
  cmd->add_option("scenario", a.scenario, "Scenario file, or a built-in name")->required();
  cmd->add_option("--out", a.out_dir, "Output folder (default: captures/esys_<scenario name>)");
  cmd->add_option("--set", a.assignments, "Set a scenario key, KEY=VALUE (repeatable)");
  cmd->add_option("--workers", a.opt.workers, "ESyS worker processes the model is set up for")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--stiffness-bins", a.opt.stiffness_bins, "Bond groups by stiffness")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--strength-bins", a.opt.strength_bins, "Bond groups by tensile strength")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--grain-stiffness", a.opt.grain_stiffness,
                  "The clumps' member bonds as this many times the clump material's stiffness (default 1)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--tiles", a.tiles,
                  "NX,NY: a block of NX x NY copies of the specimen (for timing; nothing "
                  "bonded across the seams)")
      ->delimiter(',')
      ->expected(2);
  cmd->add_flag("--run", a.run,
                "Then run it under mpirun, read it back, run bpm2d's own test and write side_by_side.csv");
  cmd->add_option("--shear-bins", a.opt.shear_bins, "Bond groups by shear strength")
      ->check(CLI::PositiveNumber);
  return cmd;
}

namespace {

/// Runs the exported model in ESyS, reads it back, runs bpm2d's own test of the same scenario and
/// prints and writes (DIR/side_by_side.csv) the two engines' results and wall times.
void run_both(const Scenario& s, const std::filesystem::path& dir, int workers) {
  const auto t0 = std::chrono::steady_clock::now();
  // mpirun runs without a shell (app/subprocess.h): the folder is an argument, never a command.
  const std::vector<std::string> argv = esys_run_argv(dir, workers);
  const std::filesystem::path log = dir / "esys.log";
  std::printf("running: %s > %s\n", command_line_for_display(argv).c_str(),
              command_line_for_display({log.string()}).c_str());
  const ProcessResult run = run_program(argv, log);
  if (!run.started)
    throw std::runtime_error("cannot start mpirun (is esys-particle installed? assets/debian-packages.txt)");
  if (run.exit_status != 0)
    throw std::runtime_error("the ESyS-Particle run failed (exit status " + std::to_string(run.exit_status) +
                             "): see " + log.string());
  const double esys_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const nlohmann::json e = import_esys_results(dir);
  World world;
  const auto t1 = std::chrono::steady_clock::now();
  const ExperimentResult r = run_experiment(world, s);
  const double bpm_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  const Metrics& m = r.test.metrics;
  struct Row {
    const char* name;
    double bpm, esys;
  };
  const Row rows[] = {
      {"E (GPa)", m.youngs_modulus / 1e9, e.at("youngs_modulus_GPa").get<double>()},
      {"Poisson's ratio", m.poisson_ratio, e.at("poisson_ratio").get<double>()},
      {"peak (MPa)", m.peak_stress / 1e6, e.at("peak_strength_MPa").get<double>()},
      {"axial strain at peak", m.peak_strain, e.at("peak_axial_strain").get<double>()},
      {"crack initiation (MPa)", m.crack_initiation / 1e6, e.at("crack_initiation_MPa").get<double>()},
      {"crack damage (MPa)", m.crack_damage / 1e6, e.at("crack_damage_MPa").get<double>()},
      {"cracks at peak", static_cast<double>(m.cracks_at_peak), e.at("cracks_at_peak").get<double>()},
      {"test steps", static_cast<double>(r.test.steps), e.at("steps").get<double>()},
      {"wall time (s)", bpm_s, esys_s}};
  std::ostringstream csv;
  csv << "quantity,bpm2d,esys,esys_over_bpm2d\n";
  std::printf("%-24s %14s %14s %10s\n", "", "bpm2d", "ESyS-Particle", "ESyS/bpm2d");
  for (const Row& row : rows) {
    const double ratio = row.bpm != 0.0 ? row.esys / row.bpm : 0.0;
    std::printf("%-24s %14.5g %14.5g %10.3f\n", row.name, row.bpm, row.esys, ratio);
    csv << '"' << row.name << "\"," << format_number("%.9g", row.bpm) << ','
        << format_number("%.9g", row.esys) << ',' << format_number("%.6g", ratio) << '\n';
  }
  std::printf("bpm2d's wall time: genesis and test on %s; ESyS's: its run with %d workers\n",
              s.solver.threads > 0 ? (std::to_string(s.solver.threads) + " thread(s)").c_str() : "all cores",
              workers);
  write_file_atomic(dir / "side_by_side.csv", csv.str());
}

}  // namespace

int export_command(const EsysArgs& a) {
  const Scenario s = with_assignments(resolve_scenario(a.scenario), a.assignments);
  EsysExportOptions opt = a.opt;
  if (!a.tiles.empty()) {
    if (a.tiles.size() != 2 || a.tiles[0] < 1 || a.tiles[1] < 1)
      throw InputError("--tiles: give NX,NY, each at least 1");
    opt.tiles_x = a.tiles[0], opt.tiles_y = a.tiles[1];
  }
  const std::filesystem::path dir = a.out_dir.empty() ? std::filesystem::path("captures") / ("esys_" + s.name)
                                                      : std::filesystem::path(a.out_dir);
  check_output_folder(dir);
  const nlohmann::json j = export_esys(s, dir, opt);
  const nlohmann::json& m = j.at("mapping");
  std::printf(
      "%s: %zu particles, %zu bonds in %zu groups (rms from each bond's own value, over the mean: stiffness "
      "%.2f %%, "
      "tensile strength %.2f %%, shear strength %.2f %%)\n",
      dir.string().c_str(), j.at("particles").get<std::size_t>(), j.at("bonds").get<std::size_t>(),
      j.at("bond_groups").size(), 100.0 * m.at("kr_rms_relative").get<double>(),
      100.0 * m.at("fn_max_rms_relative").get<double>(), 100.0 * m.at("fs_max_rms_relative").get<double>());
  std::printf("bond gaps (distance - r1 - r2) over bond radius: rms %.3g, largest %.3g\n",
              m.at("gap_over_bond_radius_rms").get<double>(), m.at("gap_over_bond_radius_max").get<double>());
  if (!a.run) {
    std::printf("run it: %s\n", command_line_for_display(esys_run_argv(dir, a.opt.workers)).c_str());
    return 0;
  }
  run_both(s, dir, a.opt.workers);
  return 0;
}

CLI::App* add_import_results(CLI::App& app, EsysArgs& a) {
  auto* cmd = app.add_subcommand("import-results",
                                 "Read another engine's run of an exported model back into series.csv and "
                                 "summary.json");
  add_engine_option(cmd, a);
  cmd->add_option("dir", a.dir, "The exported model's folder, after its run")->required();
  return cmd;
}

int import_results_command(const EsysArgs& a) {
  PlatenTestResult test;
  const nlohmann::json j = import_esys_results(a.dir, &test);
  std::printf("%s: E %.4g GPa, nu %.3g, peak %.4g MPa, %s cracks at the peak\n", a.dir.c_str(),
              j.at("youngs_modulus_GPa").get<double>(), j.at("poisson_ratio").get<double>(),
              j.at("peak_strength_MPa").get<double>(), j.at("cracks_at_peak").dump().c_str());
  // The curves as bpm2d draws a run's (curves.png), once the results are written.
  std::string why_not;
  if (!plot_test_curves(std::filesystem::path(a.dir) / "curves.png", test, "ESyS-Particle: " + a.dir,
                        why_not))
    throw FigureFailed("curves.png: " + why_not);
  return 0;
}

}  // namespace bpm2d
