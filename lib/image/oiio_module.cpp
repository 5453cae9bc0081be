// Loading the OpenImageIO module and adapting its C interface (oiio_module.h).
#include "image/oiio_module.h"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <vector>

#include "oiio_module/sphc_oiio.h"

namespace sphc {

namespace fs = std::filesystem;

namespace {

constexpr const char* kModuleFile = "libsphc_oiio.so";
constexpr size_t kErrorSize = 2048;

struct OiioModule {
  std::string path;  // where it was loaded from
  decltype(&sphc_oiio_open) open = nullptr;
  decltype(&sphc_oiio_read) read = nullptr;
  decltype(&sphc_oiio_close) close = nullptr;
  decltype(&sphc_oiio_write) write = nullptr;
};

std::vector<std::string> module_candidates() {
  if (const char* chosen = std::getenv("SPHC_OIIO_MODULE"); chosen && *chosen) return {chosen};
  std::vector<std::string> candidates;
  std::error_code ec;
  const fs::path executable = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    candidates.push_back((executable.parent_path() / kModuleFile).string());
    candidates.push_back((executable.parent_path().parent_path() / "lib" / "sphc" / kModuleFile).string());
  }
  candidates.push_back(SPHC_OIIO_MODULE_BUILD_PATH);
  return candidates;
}

template <class F>
bool resolve(void* handle, const char* name, F* function) {
  *function = reinterpret_cast<F>(dlsym(handle, name));
  return *function != nullptr;
}

// The first candidate that loads and has this interface version, or why none did.
Result<OiioModule> load_module() {
  std::string tried;
  for (const std::string& path : module_candidates()) {
    tried += tried.empty() ? "" : "; ";
    void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
      tried += dlerror();
      continue;
    }
    decltype(&sphc_oiio_abi_version) version = nullptr;
    OiioModule module;
    module.path = path;
    if (!resolve(handle, "sphc_oiio_abi_version", &version) || !resolve(handle, "sphc_oiio_open", &module.open) ||
        !resolve(handle, "sphc_oiio_read", &module.read) || !resolve(handle, "sphc_oiio_close", &module.close) ||
        !resolve(handle, "sphc_oiio_write", &module.write)) {
      const char* why = dlerror();
      tried += path + ": not an sphc OpenImageIO module (" + (why ? why : "a function is missing") + ")";
      dlclose(handle);
      continue;
    }
    if (version() != SPHC_OIIO_ABI_VERSION) {
      tried += path + ": interface version " + std::to_string(version()) + ", this sphc needs " +
               std::to_string(SPHC_OIIO_ABI_VERSION);
      dlclose(handle);
      continue;
    }
    return module;  // never unloaded: OpenImageIO keeps global state until exit
  }
  return Status::Unsupported(std::string("the OpenImageIO module that reads and writes every format but EXR cannot be loaded (") +
                             tried + "); build the sphc_oiio target or set SPHC_OIIO_MODULE to its " + kModuleFile);
}

const Result<OiioModule>& oiio_module() {
  static const Result<OiioModule> module = load_module();
  return module;
}

class ModuleInput final : public RasterInput {
 public:
  ModuleInput(const OiioModule& module, sphc_oiio_input* input, std::string path, RasterHeader header)
      : module_(module), input_(input), path_(std::move(path)) {
    header_ = std::move(header);
  }
  ~ModuleInput() override { module_.close(input_); }
  ModuleInput(const ModuleInput&) = delete;
  ModuleInput& operator=(const ModuleInput&) = delete;

  Status read(std::span<const int> channels, float* out) override {
    char error[kErrorSize] = {};
    if (module_.read(input_, channels.data(), static_cast<int>(channels.size()), out, error, sizeof error) != 0) {
      return Status::Io(path_ + ": cannot read pixels: " + error);
    }
    return Status::Ok();
  }

 private:
  const OiioModule& module_;
  sphc_oiio_input* input_;
  std::string path_;
};

}  // namespace

Result<std::unique_ptr<RasterInput>> open_with_oiio_module(const std::string& path) {
  const Result<OiioModule>& module = oiio_module();
  if (!module) return Status::Unsupported(path + ": not an EXR file, and " + module.status().message());
  sphc_oiio_header header{};
  char error[kErrorSize] = {};
  sphc_oiio_input* input = module->open(path.c_str(), &header, error, sizeof error);
  if (!input) return Status::Io(path + ": cannot read image: " + error);
  RasterHeader raster;
  raster.width = header.width;
  raster.height = header.height;
  raster.depth = header.depth;
  raster.channels = header.channels;
  raster.alpha_channel = header.alpha_channel;
  raster.dds_cube = header.dds_cube != 0;
  raster.dds_cube_sides = header.dds_cube_sides;
  return std::unique_ptr<RasterInput>(std::make_unique<ModuleInput>(module.value(), input, path, std::move(raster)));
}

Result<std::string> oiio_module_path() {
  const Result<OiioModule>& module = oiio_module();
  if (!module) return module.status();
  return module->path;
}

Status write_with_oiio_module(const std::string& path, int width, int height, int channels, SampleType type,
                              const void* pixels) {
  const Result<OiioModule>& module = oiio_module();
  if (!module) return Status::Unsupported("not an EXR file, and " + module.status().message());
  char error[kErrorSize] = {};
  if (module->write(path.c_str(), width, height, channels, type == SampleType::kUint8, pixels, error, sizeof error) != 0) {
    return Status::Io(error);
  }
  return Status::Ok();
}

}  // namespace sphc
