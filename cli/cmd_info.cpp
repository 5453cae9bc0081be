// sphc info: what a blob holds.
#include <spdlog/spdlog.h>

#include <iostream>

#include "cli/common.h"
#include "codec/codec.h"
#include "image/io.h"

namespace sphc::cli {
namespace {

struct InfoCommandOptions {
  std::string blob;
  bool json = false;
};

int run_info(const InfoCommandOptions& o) {
  auto bytes = read_file(o.blob);
  if (!bytes.ok()) { spdlog::error("{}", bytes.status().message()); return kExitFailed; }
  auto decoded = decode_blob(bytes.value());
  if (!decoded.ok()) { spdlog::error("{}: {}", o.blob, decoded.status().message()); return kExitFailed; }
  const DecodedBlob& d = decoded.value();
  nlohmann::json j;
  j["file"] = o.blob;
  j["format_version"] = d.header.format_version;
  j["model"] = d.model->spec();
  j["kind"] = std::string(format::to_string(d.header.kind));
  j["kind_id"] = static_cast<int>(d.header.kind);
  j["model_version"] = d.header.model_version;
  j["domain"] = std::string(to_string(d.header.domain));
  j["channels"] = d.header.channels;
  j["precision"] = std::string(format::to_string(d.header.precision));
  j["bytes"] = d.total_bytes;
  j["config_bytes"] = d.config_bytes;
  j["payload_bytes"] = d.payload_bytes;
  j["parameters"] = d.model->describe();
  if (o.json) {
    print_json(j, false);
    return kExitOk;
  }
  std::cout << o.blob << "\n";
  std::cout << "  model      " << j["model"].get<std::string>() << " (kind " << j["kind_id"] << ", model version "
            << int(d.header.model_version) << ")\n";
  std::cout << "  format     version " << int(d.header.format_version) << "\n";
  std::cout << "  domain     " << j["domain"].get<std::string>() << ", " << d.header.channels << " channel(s), "
            << j["precision"].get<std::string>() << "\n";
  std::cout << "  size       " << d.total_bytes << " bytes (config " << d.config_bytes << ", payload "
            << d.payload_bytes << ")\n";
  for (const auto& [key, value] : j["parameters"].items()) {
    std::cout << "  " << key << std::string(key.size() < 11 ? 11 - key.size() : 1, ' ') << value.dump() << "\n";
  }
  return kExitOk;
}

}  // namespace

Command add_info_command(CLI::App& app, const GlobalOptions&) {
  auto o = std::make_shared<InfoCommandOptions>();
  CLI::App* sub = app.add_subcommand("info", "describe a blob: header, model, parameters, sizes");
  sub->add_option("blob", o->blob, "the .sphc blob")->required();
  sub->add_flag("--json", o->json, "JSON on stdout");
  return {sub, [o] { return run_info(*o); }};
}

}  // namespace sphc::cli
