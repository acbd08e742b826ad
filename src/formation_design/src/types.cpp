#include <formation_design/types.h>

#include <cmath>
#include <stdexcept>

namespace formation_design
{
int Design::robotIndex(const std::string& robot) const
{
  for (size_t i = 0; i < robots.size(); ++i)
  {
    if (robots[i] == robot)
    {
      return static_cast<int>(i);
    }
  }
  return -1;
}

const Shape* Design::findShape(const std::string& name) const
{
  for (const Shape& shape : shapes)
  {
    if (shape.name == name)
    {
      return &shape;
    }
  }
  return nullptr;
}

const Matrix& Design::shapeOffsets(const std::string& name) const
{
  const Shape* shape = findShape(name);
  if (shape == nullptr)
  {
    throw std::out_of_range("design '" + this->name + "' has no shape '" + name + "'");
  }
  return shape->offsets;
}

const ControlMode& Design::mode(int index) const
{
  if (index == 0)
  {
    return *this;
  }
  if (index < 0 || index > static_cast<int>(track_modes.size()))
  {
    throw std::out_of_range("design '" + name + "' has no mode " + std::to_string(index) + " (it has " +
                            std::to_string(modeCount()) + ")");
  }
  return track_modes[static_cast<size_t>(index - 1)];
}

int Design::modeIndex(const std::string& shape_name, double kappa) const
{
  constexpr double CURVATURE_MATCH = 1e-9;  // [1/m]; curvatures are copied, never recomputed differently
  if (std::abs(kappa) <= CURVATURE_MATCH)
  {
    return 0;
  }
  for (size_t m = 0; m < track_modes.size(); ++m)
  {
    if (track_modes[m].shape == shape_name && std::abs(track_modes[m].curvature - kappa) <= CURVATURE_MATCH)
    {
      return static_cast<int>(m) + 1;
    }
  }
  return -1;
}

std::vector<std::string> Design::shapeNames() const
{
  std::vector<std::string> names;
  for (const Shape& shape : shapes)
  {
    names.push_back(shape.name);
  }
  return names;
}

}  // namespace formation_design
