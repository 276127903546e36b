#include "hssAppData.h"

#include "vtkUnstructuredGrid.h"
#include "vtkXMLUnstructuredGridReader.h"
#include <vtk_jsoncpp.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace hss::app
{
std::string ExecutableDir()
{
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(".") : exe.parent_path().string();
}

bool EnsureDataDir(const std::string& dir, std::string& resolved, std::string& error)
{
  const fs::path bin = ExecutableDir();
  const fs::path d = dir.empty() ? (bin.parent_path() / "Data") : fs::path(dir);
  resolved = d.string();
  if (fs::exists(d / "manifest.json"))
  {
    return true;
  }
  const fs::path hss = bin / "hss";
  if (!fs::exists(hss))
  {
    error = "no meshes in '" + resolved + "' (manifest.json missing) and no '" + hss.string() +
      "' to make them; run `hss data --out " + resolved + "` or pass --data DIR";
    return false;
  }
  std::fprintf(
    stderr, "hss-app: making the meshes: %s data --out %s\n", hss.c_str(), resolved.c_str());
  const pid_t pid = fork();
  if (pid == 0)
  {
    dup2(STDERR_FILENO, STDOUT_FILENO); // keep our stdout clean
    execl(hss.c_str(), hss.c_str(), "data", "--out", resolved.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  int status = 0;
  if (pid < 0 || waitpid(pid, &status, 0) < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0 ||
    !fs::exists(d / "manifest.json"))
  {
    error = "`" + hss.string() + " data --out " + resolved + "` failed";
    return false;
  }
  return true;
}

bool LoadManifestScene(
  const std::string& dir, const std::string& scene, SceneMeshes& out, std::string& error)
{
  const fs::path manifestPath = fs::path(dir) / "manifest.json";
  std::ifstream in(manifestPath);
  if (!in)
  {
    error = "cannot read '" + manifestPath.string() + "'";
    return false;
  }
  Json::Value manifest;
  Json::CharReaderBuilder b;
  std::string errs;
  if (!Json::parseFromStream(b, in, &manifest, &errs))
  {
    error = "'" + manifestPath.string() + "' is not valid JSON: " + errs;
    return false;
  }
  const Json::Value& names = manifest["scenes"][scene];
  if (!names.isArray() || names.empty())
  {
    error = "'" + manifestPath.string() + "' lists no scene '" + scene + "'";
    return false;
  }
  out = SceneMeshes{};
  for (const Json::Value& n : names)
  {
    const std::string name = n.asString();
    const Json::Value& entry = manifest["meshes"][name];
    const std::string file = entry["file"].asString();
    if (file.empty())
    {
      error = "'" + manifestPath.string() + "' has no file for mesh '" + name + "'";
      return false;
    }
    const fs::path path = fs::path(dir) / file;
    if (!fs::exists(path))
    {
      error = "mesh file '" + path.string() + "' is missing";
      return false;
    }
    auto reader = vtkSmartPointer<vtkXMLUnstructuredGridReader>::New();
    reader->SetFileName(path.c_str());
    reader->Update();
    vtkUnstructuredGrid* g = reader->GetOutput();
    if (!g || g->GetNumberOfCells() == 0)
    {
      error = "mesh file '" + path.string() + "' has no cells";
      return false;
    }
    auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
    grid->DeepCopy(g);
    out.Names.push_back(name);
    out.Grids.push_back(grid);
    for (const std::string& key : entry.getMemberNames())
    {
      const Json::Value& v = entry[key];
      if (v.isArray() && v.size() == 3 && v[0].isNumeric())
      {
        std::ostringstream s;
        s.precision(17);
        s << v[0].asDouble() << " " << v[1].asDouble() << " " << v[2].asDouble();
        out.ManifestInfo[name + "." + key] = s.str();
      }
      else if (v.isNumeric() || v.isString())
      {
        out.ManifestInfo[name + "." + key] = v.asString();
      }
    }
  }
  return true;
}
} // namespace hss::app
