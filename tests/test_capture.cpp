// Captures: the snapshot builder on a hand-made World, the [render]/[[timeline]] schema (errors,
// round trip), trigger firing on a synthetic series, a tiny run writing PNG + MP4 + VTP, the
// render thread's error hand-back, and `bpm2d live` driven through its stdin.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>
#include <regex>
#include <sstream>
#include <thread>

#include "app/capture.h"
#include "app/plot.h"
#include "app/run.h"
#include "app/snapshot_builder.h"
#include "app/timeline_runner.h"
#include "app/vtk_writer.h"
#include "render/png_io.h"
#include "render/renderer.h"
#include "scenario/scenario_schema.h"
#include "scenario/timeline_schema.h"
#include "test_files.h"

namespace bpm2d {
namespace {

namespace fs = std::filesystem;

using test::slurp;
fs::path fresh_dir(const std::string& name) { return test::fresh_dir("capture_" + name); }

std::string builtin_text(const std::string& name) {
  for (const auto& [n, text] : embedded_scenarios())
    if (n == name) return std::string(text);
  ADD_FAILURE() << "no built-in " << name;
  return {};
}

std::string error_of(const std::string& text) {
  try {
    load_scenario_string(text, "x.toml");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a ScenarioError for:\n" << text;
  return {};
}

// --- snapshot builder ---------------------------------------------------------------------------

/// A-B-C touching in a row and bonded, D a little apart (an unbonded contact candidate with C).
struct FourDisks {
  static constexpr double R = 1e-3;
  World w;
  FourDisks() {
    MaterialSettings m;
    w.add_material(m);
    w.add_particle(Vec2(0, 0), R, 0);
    w.add_particle(Vec2(2 * R, 0), R, 0);
    w.add_particle(Vec2(4 * R, 0), R, 0);
    w.add_particle(Vec2(6.05 * R, 0), R, 0);
    w.install_bonds(0.01, 1);
    w.rebuild_neighbours();
    for (auto& f : w.contacts.fn) f = 0.0;
  }
};

TEST(SnapshotBuilder, LinkSignsFragmentsAndStressSign) {
  FourDisks d;
  World& w = d.w;
  ASSERT_EQ(w.bonds.size(), 2u);  // A-B and B-C; C-D is 0.05 R apart, beyond the bonding gap
  ASSERT_EQ(w.bonds.a[0], 0);
  ASSERT_EQ(w.bonds.b[1], 2);
  std::size_t cd = w.contacts.size();
  for (std::size_t k = 0; k < w.contacts.size(); ++k)
    if (w.contacts.a[k] == 2 && w.contacts.b[k] == 3) cd = k;
  ASSERT_LT(cd, w.contacts.size()) << "C-D should be a contact candidate";

  w.bonds.state[0].fn = 5.0;  // A-B: bond in tension, contact idle
  w.bonds.contact_fn[0] = 0.0;
  w.bonds.intact[1] = 0;       // B-C: broken bond, its contact pressing with 7 N/m
  w.bonds.state[1].fn = 99.0;  // (a broken bond's stale force must not show)
  w.bonds.contact_fn[1] = 7.0;
  w.contacts.fn[cd] = 3.0;  // C-D: unbonded contact pressing with 3 N/m
  w.set_bond_force({BondLaw::Parallel, 0},
                   {Vec2(10.0, 0.0), 0.0, 0.0});  // B pushed away from A: A-B in compression

  const std::vector<Sample> series(3);
  const Snapshot s = make_snapshot(w, series, "hand", "UCS");
  ASSERT_EQ(s.particles.size(), 4u);
  ASSERT_EQ(s.links.size(), 3u);  // both bonded pairs and the one pressing contact
  EXPECT_TRUE(s.links[0].bonded);
  EXPECT_FLOAT_EQ(s.links[0].force, 5.0f);   // tension positive
  EXPECT_FALSE(s.links[1].bonded);           // broken: drawn as a plain contact
  EXPECT_FLOAT_EQ(s.links[1].force, -7.0f);  // compression negative
  EXPECT_EQ(s.links[2].a, 2);
  EXPECT_EQ(s.links[2].b, 3);
  EXPECT_FLOAT_EQ(s.links[2].force, -3.0f);

  // Fragments: {A, B} bonded, C and D alone, numbered by lowest index.
  EXPECT_EQ(s.particles[0].fragment, 0);
  EXPECT_EQ(s.particles[1].fragment, 0);
  EXPECT_EQ(s.particles[2].fragment, 1);
  EXPECT_EQ(s.particles[3].fragment, 2);

  // A pair pushing its disks apart compresses both: sigma = F R / (2 pi R^2) each, positive.
  const double expect = 10.0 * FourDisks::R / (2.0 * std::numbers::pi * FourDisks::R * FourDisks::R);
  EXPECT_NEAR(s.particles[0].stress, expect, 1e-6 * expect);
  EXPECT_NEAR(s.particles[1].stress, expect, 1e-6 * expect);
  EXPECT_EQ(s.particles[2].stress, 0.0f);
  // The same pair pulling its disks together is tension: negative.
  w.set_bond_force({BondLaw::Parallel, 0}, {Vec2(-10.0, 0.0), 0.0, 0.0});
  EXPECT_LT(particle_mean_stress(w)[0], 0.0);

  // Bounds and inset history come along.
  EXPECT_FLOAT_EQ(s.xmin, static_cast<float>(-FourDisks::R));
  EXPECT_EQ(s.curve_strain.size(), 3u);
}

TEST(SnapshotBuilder, VtpIsWellFormedXmlWithTheRightCounts) {
  FourDisks d;
  d.w.bonds.intact[1] = 0;
  d.w.bonds.contact_fn[1] = 7.0;
  CrackEvent c;
  c.position = Vec2(3 * FourDisks::R, 0);
  c.length = 2 * FourDisks::R;
  c.mode = CrackMode::Shear;
  d.w.cracks.push_back(c);
  const VtkFrame f = make_vtk_frame(d.w, Sample{});
  ASSERT_EQ(f.links.size(), 2u);  // two bonded pairs; no pressing unbonded contact
  const std::string x = vtp_text(f);

  // Well-formed: every tag closes in order, attributes are quoted, no stray '<' or '&'.
  std::vector<std::string> stack;
  std::size_t i = 0, elements = 0;
  ASSERT_EQ(x.rfind("<?xml version=\"1.0\"?>", 0), 0u);
  i = x.find("?>") + 2;
  while (true) {
    const std::size_t lt = x.find('<', i);
    const std::string text = x.substr(i, lt == std::string::npos ? std::string::npos : lt - i);
    ASSERT_EQ(text.find('&'), std::string::npos);
    ASSERT_EQ(text.find('>'), std::string::npos) << text;
    if (lt == std::string::npos) break;
    const std::size_t gt = x.find('>', lt);
    ASSERT_NE(gt, std::string::npos);
    std::string tag = x.substr(lt + 1, gt - lt - 1);
    ASSERT_EQ(tag.find('<'), std::string::npos);
    if (tag[0] == '/') {
      ASSERT_FALSE(stack.empty()) << tag;
      EXPECT_EQ(stack.back(), tag.substr(1));
      stack.pop_back();
    } else {
      const bool self_closing = tag.back() == '/';
      const std::string name = tag.substr(0, tag.find_first_of(" /"));
      // Attributes: name="value" pairs only.
      const std::string attrs = tag.substr(name.size(), tag.size() - name.size() - (self_closing ? 1 : 0));
      EXPECT_TRUE(std::regex_match(attrs, std::regex(R"((\s+[A-Za-z_]+="[^"<&]*")*\s*)"))) << attrs;
      if (!self_closing) stack.push_back(name);
      ++elements;
      if (stack.size() == 1) {
        EXPECT_EQ(name, "VTKFile");
      }
    }
    i = gt + 1;
  }
  EXPECT_TRUE(stack.empty());
  EXPECT_GT(elements, 20u);

  // Counts: 4 particles + 2 crack end points; 4 vertices; 2 bonds + 1 crack as lines.
  EXPECT_NE(x.find("NumberOfPoints=\"6\" NumberOfVerts=\"4\" NumberOfLines=\"3\""), std::string::npos);
  const auto numbers_in = [&](const std::string& name, std::size_t from) {
    const std::size_t a = x.find("Name=\"" + name + "\"", from);
    const std::size_t open = x.find('>', a) + 1, close = x.find("</DataArray>", open);
    std::istringstream in(x.substr(open, close - open));
    std::size_t n = 0;
    for (double v; in >> v;) ++n;
    return n;
  };
  EXPECT_EQ(numbers_in("Points", 0), 18u);
  EXPECT_EQ(numbers_in("radius", 0), 6u);
  EXPECT_EQ(numbers_in("cell_type", 0), 7u);
  EXPECT_EQ(numbers_in("connectivity", x.find("<Verts>")), 4u);
  EXPECT_EQ(numbers_in("connectivity", x.find("<Lines>")), 6u);
  EXPECT_EQ(numbers_in("offsets", x.find("<Lines>")), 3u);
  EXPECT_NE(x.find("Name=\"bond_state\""), std::string::npos);
  EXPECT_NE(x.find("Name=\"crack_mode\""), std::string::npos);
}

// --- schema ---------------------------------------------------------------------------------------

TEST(TimelineSchema, ErrorsNameFileLineKeyAndSuggestion) {
  const std::string e = error_of(
      "[render]\nwidht = 640\n"                                               // line 2
      "[[timeline]]\nstep = 5\naction = \"capture\"\nfle = \"a.png\"\n"       // line 6
      "[[timeline]]\nstrain = 1e-3\naction = \"captur\"\nfile = \"b.png\"\n"  // line 9
      "[[timeline]]\nstep = 1\ncracks = 3\naction = \"stop\"\n"               // line 13
      "[[timeline]]\naction = \"stop\"\n"                                     // line 15: no trigger
      "[[timeline]]\nat = \"peak\"\naction = \"set_velocity\"\nplaten_velocity_m_s = 0.0\n"
      "[[timeline]]\nevery_strain = 1e-3\naction = \"capture\"\nfile = \"same.png\"\n"
      "[[timeline]]\nstep = 1\naction = \"capture\"\nfile = \"../out.png\"\n"
      "[[timeline]]\nstep = 1\naction = \"capture\"\nfile = \"ok.png\"\nlayers = [\"forcs\"]\n");
  EXPECT_NE(e.find("x.toml:2:1: unknown key 'render.widht'"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'render.width'?"), std::string::npos) << e;
  EXPECT_NE(e.find("x.toml:6:1: unknown key 'timeline[1].fle'"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'file'?"), std::string::npos) << e;
  EXPECT_NE(e.find("x.toml:9:10: key 'timeline[2].action' must be one of"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean \"capture\"?"), std::string::npos) << e;
  EXPECT_NE(e.find("x.toml:13:1: key 'timeline[3].cracks' is a second trigger"), std::string::npos) << e;
  EXPECT_NE(e.find("timeline[4] needs a trigger"), std::string::npos) << e;
  EXPECT_NE(e.find("'timeline[5].at' is only known once the test has ended"), std::string::npos) << e;
  EXPECT_NE(e.find("'timeline[6].file' repeats (every_strain), so it needs {n} or {step}"), std::string::npos)
      << e;
  EXPECT_NE(e.find("unknown layer \"forcs\""), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean \"forces\"?"), std::string::npos) << e;
  EXPECT_NE(e.find("'timeline[7].file' must stay inside the output folder"), std::string::npos) << e;
  // A typo of the section itself is suggested like any other section.
  EXPECT_NE(error_of("[rendr]\nwidth = 640\n").find("did you mean 'render' (a section)?"), std::string::npos);
}

TEST(TimelineSchema, RoundTripThroughToml) {
  const std::string text =
      "name = \"rt\"\n[render]\nwidth = 640\nheight = 480\nlayers = [\"forces\", \"walls\"]\nfps = 10\n"
      "crack_by_kind = true\ninset = false\npanel = true\nvideo_every_strain = 2.5e-05\n"
      "[[timeline]]\nstep = 0\naction = \"video_start\"\nfile = \"v.mp4\"\nevery_strain = 3e-4\nwidth = 320\n"
      "[[timeline]]\nstress_fraction = 0.37\naction = \"capture\"\nfile = \"f.png\"\nlayers = [\"forces\"]\n"
      "[[timeline]]\nat = \"crack_initiation\"\naction = \"vtk\"\nfile = \"ci.vtp\"\n"
      "[[timeline]]\npost_peak = 0.8\naction = \"video_stop\"\n"
      "[[timeline]]\ncracks = 10\naction = \"print\"\ntext = \"ten \\\"cracks\\\"\"\n"
      "[[timeline]]\nevery_strain = 0.001\naction = \"capture\"\nfile = \"e_{n}.png\"\n"
      "[[timeline]]\nstrain = 0.002\naction = \"set_velocity\"\nplaten_velocity_m_s = -0.01\n"
      "[[timeline]]\nstep = 90000\naction = \"stop\"\n";
  const Scenario s = load_scenario_string(text, "rt.toml");
  ASSERT_EQ(s.timeline.size(), 8u);
  EXPECT_EQ(s.render.width, 640);
  EXPECT_EQ(s.render.layers, (std::vector<std::string>{"forces", "walls"}));
  EXPECT_TRUE(s.render.panel);
  EXPECT_EQ(s.timeline[0].action, ActionKind::VideoStart);
  EXPECT_EQ(s.timeline[0].every_strain, 3e-4);  // a video_start's every_strain is its spacing
  EXPECT_EQ(s.timeline[0].trigger, TriggerKind::Step);
  EXPECT_EQ(s.timeline[1].trigger, TriggerKind::StressFraction);
  EXPECT_EQ(s.timeline[2].at, AtPoint::CrackInitiation);
  EXPECT_EQ(s.timeline[4].text, "ten \"cracks\"");
  EXPECT_EQ(s.timeline[6].platen_velocity, -0.01);
  EXPECT_EQ(s.timeline[1].line, 17u);

  const std::string saved = scenario_to_toml(s);
  const Scenario back = load_scenario_string(saved, "saved.toml");
  EXPECT_EQ(scenario_to_toml(back), saved);
  ASSERT_EQ(back.timeline.size(), s.timeline.size());
  for (std::size_t i = 0; i < s.timeline.size(); ++i) {
    const TimelineEvent &a = s.timeline[i], &b = back.timeline[i];
    SCOPED_TRACE(i);
    EXPECT_EQ(a.trigger, b.trigger);
    EXPECT_EQ(a.value, b.value);
    EXPECT_EQ(a.count, b.count);
    EXPECT_EQ(a.at, b.at);
    EXPECT_EQ(a.action, b.action);
    EXPECT_EQ(a.file, b.file);
    EXPECT_EQ(a.layers, b.layers);
    EXPECT_EQ(a.width, b.width);
    EXPECT_EQ(a.height, b.height);
    EXPECT_EQ(a.every_strain, b.every_strain);
    EXPECT_EQ(a.platen_velocity, b.platen_velocity);
    EXPECT_EQ(a.text, b.text);
  }
  EXPECT_EQ(back.render.video_every_strain, 2.5e-05);
  EXPECT_FALSE(back.render.inset);
  EXPECT_TRUE(back.render.crack_by_kind);
}

TEST(TimelineSchema, ModeChecksNameTheEvent) {
  const Scenario p = load_scenario_string("[[timeline]]\nstep = 5\naction = \"pause\"\n", "p.toml");
  try {
    check_timeline_for_mode(p, false);
    ADD_FAILURE() << "pause in a batch run must be refused";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("p.toml:1:1: timeline[1]: action \"pause\" needs `bpm2d live`"),
              std::string::npos)
        << e.what();
  }
  EXPECT_NO_THROW(check_timeline_for_mode(p, true));
  const Scenario r = load_scenario_string(
      "\n[[timeline]]\nat = \"peak\"\naction = \"capture\"\nfile = \"p.png\"\n", "r.toml");
  EXPECT_THROW(check_timeline_for_mode(r, true), ScenarioError);
  EXPECT_NO_THROW(check_timeline_for_mode(r, false));
}

TEST(TimelineSchema, LiveCommandGrammar) {
  LiveCommand c;
  EXPECT_EQ(parse_live_command("step 100", c), "");
  EXPECT_EQ(c.kind, LiveCommand::Kind::Step);
  EXPECT_EQ(c.steps, 100);
  EXPECT_EQ(parse_live_command("layer forces off", c), "");
  EXPECT_EQ(c.layer, "forces");
  EXPECT_FALSE(c.on);
  EXPECT_EQ(parse_live_command("set_velocity -0.01", c), "");
  EXPECT_EQ(c.event.platen_velocity, -0.01);
  EXPECT_EQ(parse_live_command("print hello  world", c), "");
  EXPECT_EQ(c.event.text, "hello  world");
  EXPECT_NE(parse_live_command("stp 5", c).find("did you mean 'step'?"), std::string::npos);
  EXPECT_NE(parse_live_command("layer forcs on", c).find("did you mean \"forces\"?"), std::string::npos);
  EXPECT_NE(parse_live_command("capture a.jpg", c).find("must end in .png"), std::string::npos);
  EXPECT_NE(parse_live_command("set_velocity fast", c).find("must be a number"), std::string::npos);
  EXPECT_NE(parse_live_command("step 0", c).find(">= 1"), std::string::npos);
}

// --- triggers --------------------------------------------------------------------------------------

TEST(TriggerClock, FiringOrderOnASyntheticSeries) {
  // Strain 0, 1e-4, ..., stress rising to a peak of 10 at sample 10 and falling after; one crack per
  // sample from sample 6 on.
  std::vector<Sample> series;
  for (int i = 0; i <= 16; ++i) {
    Sample s;
    s.step = 100 * i;
    s.axial_strain = 1e-4 * i;
    s.axial_stress = i <= 10 ? 1.0 * i : 10.0 - 1.5 * (i - 10);
    s.cracks_tension = std::max(0, i - 5);
    series.push_back(s);
  }
  const std::string text =
      "[[timeline]]\nstep = 250\naction = \"print\"\ntext = \"a\"\n"               // 0: sample 3 (step 300)
      "[[timeline]]\nstrain = 0.0005\naction = \"print\"\ntext = \"b\"\n"          // 1: sample 5
      "[[timeline]]\ncracks = 3\naction = \"print\"\ntext = \"c\"\n"               // 2: sample 8
      "[[timeline]]\npost_peak = 0.8\naction = \"print\"\ntext = \"d\"\n"          // 3: sample 12 (7 < 8)
      "[[timeline]]\nat = \"peak\"\naction = \"print\"\ntext = \"e\"\n"            // 4: sample 10
      "[[timeline]]\nstress_fraction = 0.37\naction = \"print\"\ntext = \"f\"\n"   // 5: sample 4 (4 >= 3.7)
      "[[timeline]]\nevery_strain = 0.00033\naction = \"print\"\ntext = \"g\"\n";  // 6: samples 0, 4, 7, 10,
                                                                                   // 14
  const Scenario sc = load_scenario_string(text, "t.toml");
  const std::vector<std::int64_t> resolved = resolve_retrospective(sc.timeline, series);
  EXPECT_EQ(resolved[4], 1000);
  EXPECT_EQ(resolved[5], 400);
  EXPECT_EQ(resolved[0], -1);  // live triggers are not resolved
  TriggerClock clock(sc.timeline, resolved);
  std::vector<std::string> log;
  for (std::size_t i = 0; i < series.size(); ++i)
    for (const auto& f : clock.on_sample(series[i]))
      log.push_back(std::to_string(i) + ":" + sc.timeline[f.event].text + std::to_string(f.occurrence));
  const std::vector<std::string> expected{"0:g1", "3:a1",  "4:f1",  "4:g2",  "5:b1", "7:g3",
                                          "8:c1", "10:e1", "10:g4", "12:d1", "14:g5"};
  EXPECT_EQ(log, expected);
  EXPECT_FALSE(clock.step_event_pending());
  EXPECT_EQ(expand_file_name("f_{n}_{step}.png", 7, 1200), "f_0007_1200.png");
}

// --- runs ------------------------------------------------------------------------------------------

std::string tiny_render_scenario() {
  std::string s(builtin_text("small_ucs"));
  s += "\n[render]\nwidth = 320\nheight = 240\nfps = 10\n"
       "[[timeline]]\nstep = 0\naction = \"video_start\"\nfile = \"v/loading.mp4\"\nevery_strain = 1e-4\n"
       "[[timeline]]\nstrain = 0.0004\naction = \"capture\"\nfile = \"forces.png\"\nlayers = [\"forces\", "
       "\"walls\"]\n"
       "[[timeline]]\nat = \"peak\"\naction = \"capture\"\nfile = \"peak.png\"\n"
       "[[timeline]]\ncracks = 1\naction = \"vtk\"\nfile = \"first_crack.vtp\"\n"
       "[[timeline]]\nstrain = 0.0011\naction = \"stop\"\n";
  return s;
}

TEST(CaptureRun, TinyScenarioWritesPngMp4AndVtpAndLeavesTheResultsUnchanged) {
  Scenario s = load_scenario_string(tiny_render_scenario(), "tiny.toml");
  s.solver.threads = 1;
  RunOptions opt;
  opt.progress = false;
  opt.figures = false;
  opt.out_dir = fresh_dir("tiny");
  const RunReport r = run_scenario(s, opt);
  EXPECT_EQ(r.test.stop_reason, "stopped by timeline");
  EXPECT_EQ(r.passes, 2);  // at = "peak" needs the finished test
  for (const char* f : {"forces.png", "peak.png", "v/loading.mp4", "first_crack.vtp"})
    EXPECT_TRUE(fs::exists(opt.out_dir / f)) << f;
  const RgbImage img = read_png(opt.out_dir / "forces.png");
  EXPECT_EQ(img.width, 320);
  EXPECT_EQ(img.height, 240);
  ASSERT_EQ(r.video_frames.count("v/loading.mp4"), 1u);
  // 0.11 % strain at a frame per 0.01 %: the start, ~11 frames, the stop frame.
  EXPECT_GE(r.video_frames.at("v/loading.mp4"), 10);
  EXPECT_LE(r.video_frames.at("v/loading.mp4"), 13);
  EXPECT_GT(fs::file_size(opt.out_dir / "v/loading.mp4"), 1000u);
  for (const auto& e : fs::recursive_directory_iterator(opt.out_dir))
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << "left a temporary file";

  // Rendering never perturbs the simulation: the same run without captures, same results.
  RunOptions off = opt;
  off.captures = false;
  off.out_dir = fresh_dir("tiny_off");
  const RunReport r2 = run_scenario(s, off);
  EXPECT_EQ(slurp(opt.out_dir / "summary.json"), slurp(off.out_dir / "summary.json"));
  EXPECT_EQ(slurp(opt.out_dir / "series.csv"), slurp(off.out_dir / "series.csv"));
  EXPECT_FALSE(fs::exists(off.out_dir / "forces.png"));
  EXPECT_TRUE(r2.captures.empty());
}

TEST(CaptureThread, RenderThreadErrorsComeBackWithTheFileAndNeverHang) {
  const fs::path dir = fresh_dir("err");
  fs::create_directories(dir);
  std::ofstream(dir / "blocker") << "a file where a folder is needed";
  CaptureOptions co;
  co.out_dir = dir;
  co.render.width = 64;
  co.render.height = 48;
  CaptureThread t(co);
  FourDisks d;
  auto snap = std::make_shared<const Snapshot>(make_snapshot(d.w, {}, "err", "UCS"));
  const ImageSpec spec{64, 48, kLayerForces};
  t.png(snap, "ok.png", spec);
  t.png(snap, "blocker/x.png", spec);  // cannot create the folder
  std::string message;
  try {
    for (int i = 0; i < 50; ++i) t.png(snap, "more.png", spec);  // fails at the latest once drained
    t.finish();
  } catch (const CaptureError& e) {
    message = e.what();
  }
  EXPECT_NE(message.find("render thread: capture 'blocker/x.png'"), std::string::npos) << message;
  EXPECT_TRUE(fs::exists(dir / "ok.png"));
  EXPECT_THROW(t.finish(), CaptureError);  // still reported, and finish() returns
}

bool wait_for(const fs::path& log, const std::string& what, std::size_t count, double seconds) {
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < seconds) {
    const std::string text = slurp(log);
    std::size_t n = 0;
    for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
    if (n >= count) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

TEST(Live, StdinCommandsSteerTheRunAndRewriteLivePng) {
  const fs::path dir = fresh_dir("live");
  fs::create_directories(dir);
  const fs::path scen = dir / "live.toml";
  std::ofstream(scen) << builtin_text("small_ucs")
                      << "\n[render]\nwidth = 480\nheight = 360\n"
                         "[[timeline]]\nstep = 0\naction = \"print\"\ntext = \"timeline says hi\"\n";
  const fs::path log = dir / "log.txt";
  const std::string cmd = std::string(BPM2D_TEST_BINARY) + " live " + scen.string() + " --threads 1 --out " +
                          (dir / "out").string() + " > " + log.string() + " 2>&1";
  FILE* p = ::popen(cmd.c_str(), "w");
  ASSERT_NE(p, nullptr);
  const auto send = [&](const std::string& lines) {
    std::fputs(lines.c_str(), p);
    std::fflush(p);
  };
  send("pause\n");
  ASSERT_TRUE(wait_for(log, "live: paused at step", 1, 30)) << slurp(log);
  send("layer forces off\nclick cracks\nbogus\ncapture a.png\nstep 200\n");
  ASSERT_TRUE(wait_for(log, "live: paused at step", 2, 30)) << slurp(log);
  send("print after step\nquit\n");
  const int rc = ::pclose(p);
  const std::string out = slurp(log);
  EXPECT_EQ(WEXITSTATUS(rc), 0) << out;
  EXPECT_NE(out.find("timeline says hi"), std::string::npos) << out;
  EXPECT_NE(out.find("live: layers clumps,cracks,walls"), std::string::npos) << out;
  // The scripted ImGui click on the panel's "cracks" button toggled that layer off.
  EXPECT_NE(out.find("live: clicked 'cracks', layers clumps,walls"), std::string::npos) << out;
  EXPECT_NE(out.find("live: error: unknown command 'bogus'"), std::string::npos) << out;
  EXPECT_NE(out.find("stopped at quit (live)"), std::string::npos) << out;
  // step 200 from the pause: the run stops again 200 steps on (samples are 50 steps apart).
  std::smatch m;
  const std::string s1 = out.substr(out.find("live: paused at step"));
  ASSERT_TRUE(std::regex_search(s1, m, std::regex(R"(paused at step (\d+)[\s\S]*paused at step (\d+))")))
      << out;
  EXPECT_EQ(std::stoll(m[2]) - std::stoll(m[1]), 200);
  EXPECT_NE(out.find("[step " + std::string(m[2]) + ","), std::string::npos) << "print after the step";
  const RgbImage live = read_png(dir / "out" / "live.png");
  EXPECT_EQ(live.width, 480);
  EXPECT_TRUE(fs::exists(dir / "out" / "a.png"));
  EXPECT_TRUE(fs::exists(dir / "out" / "summary.json"));
}

}  // namespace
}  // namespace bpm2d

namespace bpm2d {
namespace {

TEST(Gnuplot, PathsAreDataAndCommandsAreRefused) {
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::temp_directory_path() / ("bpm2d it's $(touch PWNED) -x " + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path png = dir / "a'b.png";
  std::string why;
  const std::string plot = "set terminal pngcairo size 64,64\nset output " +
                           gp_quote(png.string() + ".tmp.png") + "\nplot x\nset output\n";
  ASSERT_TRUE(run_gnuplot(plot, png.string() + ".tmp.png", png, why)) << why;
  EXPECT_TRUE(fs::exists(png));
  EXPECT_FALSE(fs::exists("PWNED"));
  EXPECT_EQ(gp_quote("|cmd"), "'./|cmd'");
  EXPECT_THROW(gp_quote("a\nb"), std::invalid_argument);
  const fs::path png2 = dir / "b.png";
  const std::string evil = "set title \"`touch PWNED2`\"\n" + plot;
  EXPECT_FALSE(run_gnuplot(evil, png2.string() + ".tmp.png", png2, why));
  EXPECT_FALSE(run_gnuplot("x = system (\"touch PWNED2\")\n" + plot, png2.string() + ".tmp.png", png2, why));
  EXPECT_FALSE(fs::exists("PWNED2"));
  fs::remove_all(dir);
}

TEST(Gnuplot, AFigureThatCannotBeDrawnIsAnErrorExitWithTheResultsWritten) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("bpm2d_nofig_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  // No gnuplot on the PATH: the run completes, its results are written, and it exits 4.
  const std::string cmd = "env PATH=/nonexistent " + std::string(BPM2D_TEST_BINARY) +
                          " run small_ucs --threads 1 --quiet --no-captures --out " + dir.string() + " > " +
                          (dir.string() + ".log") + " 2>&1";
  const int rc = std::system(cmd.c_str());
  std::ifstream in(dir.string() + ".log");
  const std::string log((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_TRUE(WIFEXITED(rc)) << log;
  EXPECT_EQ(WEXITSTATUS(rc), 4) << log;
  EXPECT_NE(log.find("bpm2d: error: figure not drawn"), std::string::npos) << log;
  EXPECT_TRUE(fs::exists(dir / "summary.json"));
  EXPECT_TRUE(fs::exists(dir / "series.csv"));
  EXPECT_FALSE(fs::exists(dir / "curves.png"));
  fs::remove_all(dir);
  fs::remove(dir.string() + ".log");
}

}  // namespace
}  // namespace bpm2d
