// The entropy study driver (libcore/study): q^cs windows matched by nominal strain, the box
// choice, and the boxes file (formats/boxes_file.hpp).
#include <catch2/catch.hpp>

#include <cmath>

#include "base/errors.hpp"
#include "formats/boxes_file.hpp"
#include "study/boxes.hpp"
#include "study/qcs_windows.hpp"

using namespace gran::study;
using gran::boxes_file::axis_from_json;
using gran::boxes_file::axis_json;
using gran::entropy::Axis;

namespace {
// The default snapshot strains of biaxial-load (percent) as recorded: each overshoots its
// request by up to one step (forward up, reverse down), as in the 8 + 8 study (30.00003, 0.99994).
struct Clock { std::vector<double> eps11; std::vector<int> phase; };
Clock study_clock() {
  const double fwd[] = {0, 0.1, 0.2, 0.4, 0.6, 1, 1.5, 2, 3, 4, 5, 6, 8, 10, 12, 14, 16, 18, 20, 22, 25, 30};
  const double rev[] = {29.9, 29.8, 29.6, 29.4, 29, 28.5, 28, 27, 26, 25, 24, 22, 20, 18, 16, 14, 12, 10, 8, 5, 1};
  Clock c;
  for (double e : fwd) { c.eps11.push_back((e + 3e-5) / 100); c.phase.push_back(1); }
  for (double e : rev) { c.eps11.push_back((e - 6e-5) / 100); c.phase.push_back(2); }
  return c;
}
}  // namespace

TEST_CASE("q^cs windows match snapshots by nominal strain (30.00003 %, 0.99994 %)", "[study]") {
  const Clock c = study_clock();
  double tol = 0;
  const auto f = select_window(c.eps11, c.phase, 1, parse_windows("25:30", "--cs-forward"), &tol);
  CHECK(tol == Approx(0.01));  // a tenth of the smallest forward gap, 0.1 %
  REQUIRE(f.size() == 2);      // both ends, 25 and 30 (the 1e-9 % tolerance found 25 alone)
  CHECK(f[0].frame == 20);
  CHECK(f[1].frame == 21);
  CHECK(f[1].recorded == Approx(30.00003).epsilon(1e-12));
  CHECK(f[1].nominal == Approx(30.0).margin(1e-12));
  const auto r = select_window(c.eps11, c.phase, 2, parse_windows("1:5", "--cs-reverse"));
  REQUIRE(r.size() == 2);  // 5 and the final 1 % (recorded 0.99994)
  CHECK(r[0].frame == 22 + 19);
  CHECK(r[1].frame == 22 + 20);
  CHECK(r[1].nominal == Approx(1.0).margin(1e-12));
  // the neighbours stay out: 22 % (forward) and 8 % (reverse) are far beyond the tolerance
  CHECK(select_window(c.eps11, c.phase, 1, parse_windows("22.5:30", "w")).size() == 2);
  // a list of windows, single strains LO = HI; the forward 25 % is not taken for the reverse
  const auto l = select_window(c.eps11, c.phase, 2, parse_windows("25:25,8:8", "w"));
  REQUIRE(l.size() == 2);
  CHECK(l[0].nominal == Approx(25.0).margin(1e-12));
  CHECK(l[1].nominal == Approx(8.0).margin(1e-12));
  CHECK(select_window(c.eps11, c.phase, 1, parse_windows("30:30", "w")).size() == 1);
  CHECK(select_window(c.eps11, c.phase, 1, parse_windows("26:29", "w")).empty());
  CHECK_THROWS_AS(parse_windows("30:25", "--cs-forward"), gran::UsageError);
  CHECK_THROWS_AS(parse_windows("25", "--cs-forward"), gran::UsageError);
  CHECK_THROWS_AS(parse_windows("", "--cs-forward"), gran::UsageError);
}

TEST_CASE("nominal strain and tolerance", "[study]") {
  CHECK(window_tolerance({0, 0.1, 0.2, 0.4}) == Approx(0.01));
  CHECK(window_tolerance({5}) == Approx(1e-3));  // one snapshot in the phase
  CHECK(nominal_strain(0.99994, 0.01) == Approx(1.0).margin(1e-12));
  CHECK(nominal_strain(29.99997, 0.05) == Approx(30.0).margin(1e-12));
  CHECK(nominal_strain(0.125003, 0.0025) == Approx(0.125).margin(1e-12));
  CHECK(std::signbit(nominal_strain(-1e-7, 0.01)) == false);
}

TEST_CASE("boxes chosen from the study's data", "[study]") {
  DataRange spin;
  for (double v : {-340.0, 12.0, 0.5, 260.0}) spin.add(v);
  spin.add(NAN);  // a frame without movements
  CHECK(spin.n == 4);
  // open: the pooled range padded by 5 % of its width (600) each side
  const Axis s = choose_axis(stated_omega("particles/spin"), spin, kBoxPad);
  CHECK(s.kind == Axis::Kind::open);
  CHECK(s.lo == Approx(-370));
  CHECK(s.hi == Approx(290));
  // open, narrower than the stated -20:20: the data decide
  DataRange dev;
  dev.add(-1.5); dev.add(2.5);
  const Axis d = choose_axis(stated_omega("particles/stress_deviator"), dev, kBoxPad);
  CHECK(d.lo == Approx(-1.7));
  CHECK(d.hi == Approx(2.7));
  // bounded: the physical lower end 0 kept, the stated 20 kept while the data stay below it ...
  DataRange p;
  p.add(0.01); p.add(7.0);
  const Axis pa = choose_axis(stated_omega("particles/stress_pressure"), p, kBoxPad);
  CHECK(pa.kind == Axis::Kind::bounded);
  CHECK(pa.lo == 0);
  CHECK(pa.hi == 20);
  // ... and widened beyond it (30 + 0.05 x 29.99)
  p.add(30.0);
  CHECK(choose_axis(stated_omega("particles/stress_pressure"), p, kBoxPad).hi == Approx(31.4995));
  // discrete: the stated integer box widened to the observed states only
  DataRange z;
  z.add(3); z.add(14);
  const Axis za = choose_axis(stated_omega("particles/coordination"), z, kBoxPad);
  CHECK(za.lo == 2);
  CHECK(za.hi == 14);
  // periodic: the period whatever the data
  DataRange o;
  o.add(0.1); o.add(3.0);
  const Axis oa = choose_axis(stated_omega("contacts/orientation"), o, kBoxPad);
  CHECK(oa.lo == 0);
  CHECK(oa.hi == Approx(M_PI));
  // constant open axis: width 1; no data: the stated axis
  DataRange c;
  c.add(2.0); c.add(2.0);
  CHECK(choose_axis(stated_omega("voids/shear"), c, kBoxPad).lo == Approx(1.5));
  CHECK(choose_axis(stated_omega("voids/shear"), DataRange{}, kBoxPad).hi == 100);
  // round trip through the boxes file format
  const Axis back = axis_from_json(axis_json(s), "t");
  CHECK(back.lo == s.lo);
  CHECK(back.hi == s.hi);
  CHECK(back.kind == s.kind);
  CHECK_THROWS_AS(axis_from_json(nlohmann::json{{"lo", 1}, {"hi", 0}, {"kind", "open"}}, "t"), gran::DataError);
  CHECK_THROWS_AS(axis_from_json(nlohmann::json{{"lo", 0}, {"hi", 1}, {"kind", "torus"}}, "t"), gran::DataError);
}
