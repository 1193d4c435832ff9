// Unit tests of the SPH stable time step (src/core/sph/timestep.h) and of the VTK image
// writer (src/core/io/vtk_image.h): each limit's formula, which one binds, and .vti/.pvti
// files written and parsed back (extents, origin, spacing, values bit for bit).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "core/io/vtk_image.h"
#include "core/sph/timestep.h"

using namespace fluids;

TEST(StepLimits, EachLimitsFormula) {
  const double h = 1.5e-4, vsig = 12.0, nu = 1e-6, a = 9.81;
  EXPECT_DOUBLE_EQ(sph::courant_limit(h, vsig), 0.6 * h / vsig);
  EXPECT_DOUBLE_EQ(sph::viscous_limit(h, nu), 0.125 * h * h / nu);
  EXPECT_DOUBLE_EQ(sph::accel_limit(h, a), 0.25 * std::sqrt(h / a));
  // t_d = rho_p d^2 / (18 mu): a 1 mm grain of 2500 kg/m3 in water, 0.139 s
  EXPECT_DOUBLE_EQ(sph::drag_relaxation_time(2500.0, 1e-3, 1e-3), 2500.0 * 1e-6 / 18e-3);
  EXPECT_NEAR(sph::drag_relaxation_time(2500.0, 1e-3, 1e-3), 0.138889, 1e-6);
  // no viscosity, no acceleration: no limit
  EXPECT_TRUE(std::isinf(sph::viscous_limit(h, 0.0)));
  EXPECT_TRUE(std::isinf(sph::accel_limit(h, 0.0)));
}

TEST(StepLimits, MinAndBindingNameTheSmallest) {
  sph::StepLimits l;
  // nothing set: all infinite, min is infinite
  EXPECT_TRUE(std::isinf(l.min()));
  const double values[6] = {6.0, 5.0, 4.0, 3.0, 2.0, 1.0};
  const char *names[6] = {"Courant", "viscous", "acceleration", "drag relaxation", "coupled drag", "capillary"};
  for (int binding = 0; binding < 6; binding++) {
    sph::StepLimits s;
    double *slot[6] = {&s.courant, &s.viscous, &s.accel, &s.drag, &s.coupled_drag, &s.capillary};
    for (int k = 0; k < 6; k++) *slot[k] = 10.0 + values[k];
    *slot[binding] = 0.5;  // this one binds
    EXPECT_EQ(s.min(), 0.5) << names[binding];
    EXPECT_EQ(std::string(s.binding()).rfind(names[binding], 0), 0u) << s.binding();
  }
  // the formulas in the names
  sph::StepLimits c;
  c.courant = 1.0;
  EXPECT_STREQ(c.binding(), "Courant (0.6 h/v_sig)");
  c.viscous = 0.1;
  EXPECT_STREQ(c.binding(), "viscous (0.125 h^2/nu)");
  c.accel = 0.01;
  EXPECT_STREQ(c.binding(), "acceleration (0.25 sqrt(h/|a|))");
  c.drag = 0.001;
  EXPECT_STREQ(c.binding(), "drag relaxation (t_d/5)");
  c.coupled_drag = 1e-4;
  EXPECT_EQ(std::string(c.binding()).rfind("coupled drag (1/(beta", 0), 0u);
  c.capillary = 1e-5;
  EXPECT_STREQ(c.binding(), "capillary (0.25 sqrt(rho h^3/(2 pi sigma)))");
  // water at h = 0.15 mm, sigma 0.072: 0.25 sqrt(1000 x 3.375e-12/(2 pi 0.072)) = 2.159e-5 s
  EXPECT_NEAR(sph::capillary_limit(1.5e-4, 1000.0, 0.072), 2.1593e-5, 1e-9);
  EXPECT_TRUE(std::isinf(sph::capillary_limit(1.5e-4, 1000.0, 0.0)));
  // a tie goes to the first in the order Courant, viscous, acceleration, drag, coupled drag
  sph::StepLimits t;
  t.viscous = t.drag = 2.0;
  EXPECT_EQ(std::string(t.binding()).rfind("viscous", 0), 0u);
}

// --- VTK: a minimal reader of what write_vti/write_pvti write -----------------------
namespace {
std::string slurp(const std::string &path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
std::string attribute(const std::string &text, const std::string &name, std::size_t from = 0) {
  const std::size_t p = text.find(name + "=\"", from);
  if (p == std::string::npos) return "";
  const std::size_t a = p + name.size() + 2;
  return text.substr(a, text.find('"', a) - a);
}
std::vector<double> numbers(const std::string &s) {
  std::vector<double> v;
  std::istringstream in(s);
  double x;
  while (in >> x) v.push_back(x);
  return v;
}
// values of the DataArray named `name`
std::vector<double> data_array(const std::string &text, const std::string &name, int &components) {
  const std::size_t p = text.find("Name=\"" + name + "\"");
  if (p == std::string::npos) return {};
  components = std::stoi(attribute(text, "NumberOfComponents", p));
  const std::size_t a = text.find('>', p) + 1;
  return numbers(text.substr(a, text.find("</DataArray>", a) - a));
}
std::string temp_name(const char *stem) {
  return std::string("/tmp/fluids_vtk_") + stem + "_" + std::to_string(getpid());
}
}  // namespace

TEST(VtkImage, PieceWrittenAndParsedBack) {
  const io::VtkExtent e{{2, 1, 0}, {5, 3, 2}};  // 3 x 2 x 2 cells
  const int n = 3 * 2 * 2;
  io::VtkField rho{"density", 1, {}}, vel{"velocity", 3, {}};
  for (int c = 0; c < n; c++) {
    rho.values.push_back(1.0 + c / 3.0 + 1e-17 * c);  // values that need all 17 digits
    for (int d = 0; d < 3; d++) vel.values.push_back(std::pow(-1.0, c) * (c + 0.1 * d) * M_PI * 1e-5);
  }
  const double origin[3] = {-0.5, 0.25, 1.0 / 3.0};
  const std::string path = temp_name("piece") + ".vti";
  ASSERT_TRUE(io::write_vti(path, e, origin, 0.1, {rho, vel}));
  const std::string text = slurp(path);
  EXPECT_NE(text.find("type=\"ImageData\""), std::string::npos);
  EXPECT_EQ(attribute(text, "WholeExtent"), "2 5 1 3 0 2");
  EXPECT_EQ(attribute(text, "Extent", text.find("<Piece")), "2 5 1 3 0 2");
  const auto o = numbers(attribute(text, "Origin")), sp = numbers(attribute(text, "Spacing"));
  ASSERT_EQ(o.size(), 3u);
  ASSERT_EQ(sp.size(), 3u);
  for (int d = 0; d < 3; d++) {
    EXPECT_EQ(o[d], origin[d]);  // bitwise: %.17g round-trips doubles
    EXPECT_EQ(sp[d], 0.1);
  }
  int c1 = 0, c3 = 0;
  const auto r = data_array(text, "density", c1), v = data_array(text, "velocity", c3);
  EXPECT_EQ(c1, 1);
  EXPECT_EQ(c3, 3);
  ASSERT_EQ(r.size(), rho.values.size());
  ASSERT_EQ(v.size(), vel.values.size());
  for (std::size_t i = 0; i < r.size(); i++) EXPECT_EQ(r[i], rho.values[i]) << i;
  for (std::size_t i = 0; i < v.size(); i++) EXPECT_EQ(v[i], vel.values[i]) << i;
  std::remove(path.c_str());
  // an unwritable path is reported
  EXPECT_FALSE(io::write_vti("/nonexistent-dir/x.vti", e, origin, 0.1, {rho}));
}

TEST(VtkImage, ParallelHeaderListsPiecesAndFields) {
  const io::VtkExtent whole{{0, 0, 0}, {8, 4, 6}};
  const std::vector<io::VtkExtent> pieces = {{{0, 0, 0}, {4, 4, 6}}, {{4, 0, 0}, {8, 4, 6}}};
  const std::vector<std::string> files = {"f_10_p0.vti", "f_10_p1.vti"};
  const double origin[3] = {0, 0, 0};
  const std::vector<io::VtkField> fields = {{"density", 1, {}}, {"velocity", 3, {}}, {"solid", 1, {}}};
  const std::string path = temp_name("whole") + ".pvti";
  ASSERT_TRUE(io::write_pvti(path, whole, origin, 2.5, pieces, files, fields));
  const std::string text = slurp(path);
  EXPECT_NE(text.find("type=\"PImageData\""), std::string::npos);
  EXPECT_EQ(attribute(text, "WholeExtent"), "0 8 0 4 0 6");
  EXPECT_EQ(attribute(text, "GhostLevel"), "0");
  EXPECT_EQ(numbers(attribute(text, "Spacing")), std::vector<double>({2.5, 2.5, 2.5}));
  // the pieces, in order, with their extents and sources; together they tile the whole
  std::regex piece_re("<Piece Extent=\"([^\"]+)\" Source=\"([^\"]+)\"/>");
  std::vector<std::string> ext, src;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), piece_re); it != std::sregex_iterator(); ++it) {
    ext.push_back((*it)[1]);
    src.push_back((*it)[2]);
  }
  EXPECT_EQ(ext, std::vector<std::string>({"0 4 0 4 0 6", "4 8 0 4 0 6"}));
  EXPECT_EQ(src, files);
  long cells = 0;
  for (const auto &p : pieces) cells += long(p.hi[0] - p.lo[0]) * (p.hi[1] - p.lo[1]) * (p.hi[2] - p.lo[2]);
  EXPECT_EQ(cells, 8L * 4 * 6);
  // one PDataArray per field with its components
  std::regex field_re("<PDataArray type=\"Float64\" Name=\"(\\w+)\" NumberOfComponents=\"(\\d)\"/>");
  std::vector<std::string> got;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), field_re); it != std::sregex_iterator(); ++it)
    got.push_back(std::string((*it)[1]) + ":" + std::string((*it)[2]));
  EXPECT_EQ(got, std::vector<std::string>({"density:1", "velocity:3", "solid:1"}));
  std::remove(path.c_str());
  EXPECT_FALSE(io::write_pvti("/nonexistent-dir/x.pvti", whole, origin, 1.0, pieces, files, fields));
}

#include "core/sph/eos.h"

// The hydrostatic start for any Tait exponent: dP/d(depth) = rho(P) g, checked by
// integrating it numerically (RK4) for gamma 7, 3, 1.5 and the isothermal gamma = 1 (whose
// closed form is the exponential: the power form degenerates there).
TEST(Eos, HydrostaticDensityForEveryGammaIntegratesDpDz) {
  for (double gamma : {7.0, 3.0, 1.5, 1.0}) {
    sph::TaitEos eos;
    eos.rho0 = 1000.0;
    eos.gamma = gamma;
    eos.B = sph::TaitEos::B_from_sound_speed(eos.rho0, 2.0, gamma);  // c0 = 2 m/s: a strong effect
    const double g = 9.81, depth = 0.05;
    double p = 0.0, z = 0.0;
    const int n = 2000;
    const double dz = depth / n;
    auto rate = [&](double pp) { return eos.density_at_pressure(pp, 1.0) * g; };
    for (int k = 0; k < n; k++, z += dz) {
      const double k1 = rate(p), k2 = rate(p + 0.5 * dz * k1), k3 = rate(p + 0.5 * dz * k2), k4 = rate(p + dz * k3);
      p += dz / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
    const double rho = eos.hydrostatic_density(g, depth);
    EXPECT_NEAR(rho / eos.density_at_pressure(p, 1.0), 1.0, 1e-12) << "gamma " << gamma;
    EXPECT_GT(rho / eos.rho0 - 1.0, 0.09) << "gamma " << gamma;  // c0 = 2 m/s, 5 cm: about 10%
  }
}
