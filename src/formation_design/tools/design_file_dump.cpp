// design_file_dump DESIGN [--robot NAME]: prints what the C++ reader reads of a design file, as JSON with
// exact numbers, so other readers (scripts/design_file.py) can be compared with it. Exit 2 on a bad file.
#include <formation_design/design_file.h>
#include <formation_design/number_format.h>

#include <iostream>

namespace
{
using formation_design::Matrix;

std::string quoted(const std::string& s)
{
  std::string out = "\"";
  for (char c : s)
  {
    if (c == '"' || c == '\\')
    {
      out.push_back('\\');
    }
    out.push_back(c);
  }
  return out + "\"";
}

std::string matrixJson(const Matrix& m)
{
  std::string out = "[";
  for (Eigen::Index i = 0; i < m.rows(); ++i)
  {
    out += i > 0 ? ", [" : "[";
    for (Eigen::Index j = 0; j < m.cols(); ++j)
    {
      out += j > 0 ? ", " : "";
      formation_design::appendNumber(&out, m(i, j));
    }
    out += "]";
  }
  return out + "]";
}

std::string number(double v)
{
  return formation_design::formatNumber(v);
}
}  // namespace

int main(int argc, char** argv)
{
  if (argc != 2 && !(argc == 4 && std::string(argv[2]) == "--robot"))
  {
    std::cerr << "usage: design_file_dump DESIGN [--robot NAME]\n";
    return 1;
  }
  try
  {
    const auto options =
        argc == 4 ? formation_design::ReadOptions::robotOnly(argv[3]) : formation_design::ReadOptions();
    const formation_design::Design d = formation_design::loadDesign(argv[1], options);
    std::cout << "{\"name\": " << quoted(d.name) << ",\n \"robots\": [";
    for (size_t i = 0; i < d.robots.size(); ++i)
    {
      std::cout << (i ? ", " : "") << quoted(d.robots[i]);
    }
    std::cout << "],\n \"nominal_speed\": " << number(d.nominal_speed)
              << ",\n \"path_heading\": " << number(d.path_heading) << ",\n \"H\": " << matrixJson(d.H())
              << ",\n \"shapes\": {";
    for (size_t i = 0; i < d.shapes.size(); ++i)
    {
      std::cout << (i ? ", " : "") << quoted(d.shapes[i].name) << ": " << matrixJson(d.shapes[i].offsets);
    }
    const auto& l = d.limits;
    std::cout << "},\n \"limits\": {\"max_linear_speed\": " << number(l.max_linear_speed)
              << ", \"max_angular_speed\": " << number(l.max_angular_speed)
              << ", \"max_linear_acceleration\": " << number(l.max_linear_acceleration)
              << ", \"max_angular_acceleration\": " << number(l.max_angular_acceleration) << "},\n \"states\": [";
    for (size_t i = 0; i < d.states.size(); ++i)
    {
      std::cout << (i ? ", " : "") << quoted(d.states[i]);
    }
    std::cout << "],\n \"observers\": {";
    bool first = true;
    for (int i = 0; i < d.robotCount(); ++i)
    {
      if (!d.robot_block_loaded[i])
      {
        continue;
      }
      const auto& o = d.observers[i];
      std::cout << (first ? "" : ",\n   ") << quoted(d.robots[i]) << ": {\"order\": " << o.order
                << ", \"exact\": " << (o.exact ? "true" : "false") << ", \"L\": " << matrixJson(o.L) << "}";
      first = false;
    }
    const auto& s = d.scenario;
    std::cout << "},\n \"scenario\": {\"duration\": " << number(s.duration)
              << ", \"settle_time\": " << number(s.settle_time) << ", \"initial_poses\": [";
    for (size_t i = 0; i < s.initial_poses.size(); ++i)
    {
      const auto& p = s.initial_poses[i];
      std::cout << (i ? ", [" : "[") << number(p.x) << ", " << number(p.y) << ", " << number(p.theta) << "]";
    }
    std::cout << "], \"schedule\": [";
    for (size_t i = 0; i < s.schedule.size(); ++i)
    {
      const auto& e = s.schedule[i];
      std::cout << (i ? ", " : "") << "{\"t\": " << number(e.time);
      if (e.shape)
      {
        std::cout << ", \"shape\": " << quoted(*e.shape);
      }
      if (e.heading)
      {
        std::cout << ", \"heading\": " << number(*e.heading);
      }
      std::cout << "}";
    }
    std::cout << "]},\n \"verification\": {\"exact\": " << (d.verification.exact ? "true" : "false")
              << ", \"spectral_abscissa\": " << number(d.verification.spectral_abscissa) << "}}\n";
  }
  catch (const formation_design::DesignFileError& e)
  {
    std::cerr << e.what() << "\n";
    return 2;
  }
  return 0;
}
