#include <formation_design/design_file.h>

#include <sys/stat.h>
#include <unistd.h>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

namespace formation_design
{
std::string readTextFile(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  if (!in)
  {
    throw DesignFileError(path + ": cannot read: " + std::strerror(errno));
  }
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

bool writeFileAtomically(const std::string& path, const std::string& content, std::string* error)
{
  const size_t slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
  const std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
  std::string tmpl = dir + "/." + base + ".tmpXXXXXX";
  std::vector<char> name(tmpl.begin(), tmpl.end());
  name.push_back('\0');
  const int fd = mkstemp(name.data());
  if (fd < 0)
  {
    *error = path + ": cannot create a temporary file in " + dir + ": " + std::strerror(errno);
    return false;
  }
  const std::string tmp_path(name.data());
  size_t written = 0;
  bool ok = true;
  while (written < content.size())
  {
    const ssize_t n = ::write(fd, content.data() + written, content.size() - written);
    if (n < 0)
    {
      if (errno == EINTR)
      {
        continue;
      }
      *error = tmp_path + ": write failed: " + std::strerror(errno);
      ok = false;
      break;
    }
    written += static_cast<size_t>(n);
  }
  if (ok && ::fsync(fd) != 0)
  {
    *error = tmp_path + ": fsync failed: " + std::strerror(errno);
    ok = false;
  }
  // mkstemp creates the file 0600; a design or report is an ordinary, world-readable file.
  if (ok && ::fchmod(fd, 0644) != 0)
  {
    *error = tmp_path + ": chmod failed: " + std::strerror(errno);
    ok = false;
  }
  if (::close(fd) != 0 && ok)
  {
    *error = tmp_path + ": close failed: " + std::strerror(errno);
    ok = false;
  }
  if (ok && std::rename(tmp_path.c_str(), path.c_str()) != 0)
  {
    *error = path + ": rename from the temporary file failed: " + std::strerror(errno);
    ok = false;
  }
  if (!ok)
  {
    std::remove(tmp_path.c_str());
  }
  return ok;
}

}  // namespace formation_design
