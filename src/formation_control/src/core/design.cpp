#include "formation_control/design.h"

namespace formation_control
{
bool parseDesign(const std::string& text, Design* design, std::string* error, const ReadOptions& options)
{
  try
  {
    *design = formation_design::parseDesign(text, options);
    return true;
  }
  catch (const formation_design::DesignFileError& e)
  {
    *error = e.what();
    return false;
  }
}

bool loadDesignFile(const std::string& path, Design* design, std::string* error, const ReadOptions& options)
{
  try
  {
    *design = formation_design::loadDesign(path, options);
    return true;
  }
  catch (const formation_design::DesignFileError& e)
  {
    *error = e.what();
    return false;
  }
}

}  // namespace formation_control
