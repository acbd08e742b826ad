#include <formation_design/types.h>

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
