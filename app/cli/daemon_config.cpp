// SPDX-License-Identifier: MIT
#include "app/cli/daemon_config.hpp"

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "app/cli/args.hpp"
#include "app/cli/daemon_config_schema.hpp"
#include "app/cli/texture_option.hpp"
#include "app/rig/yaml_file.hpp"
#include "platform/atomic_file.hpp"

namespace fabmark::cli {

namespace {

// A config a person writes is a few hundred bytes; a megabyte is a mistake.
constexpr std::size_t kMaxConfigBytes = std::size_t{1} << 20;

}  // namespace

Result<DaemonConfig> read_config(const std::string& path) {
  auto text = read_file(path, kMaxConfigBytes);
  if (!text) return text.status();
  return parse_config(*text, path);
}

Result<DaemonConfig> parse_config(const std::string& text, const std::string& path) {
  cv::FileStorage fs;
  FABMARK_TRY(yaml::parse_yaml(text, path, fs));
  const yaml::Fields f(path, fs.root(), "");
  // Names and ranges from the schema (daemon_config_schema.cpp), the README's table.
  FABMARK_TRY(f.only_keys(yaml::keys_under(daemon_config_keys(), "")));
  const auto number = [&](const char* key, double& out) {
    return f.number(yaml::key_at(daemon_config_keys(), key), out);
  };
  DaemonConfig c;
  FABMARK_TRY(f.text("rig", c.rig));
  if (f.has("rig_file")) {  // the spelling before one rig file: `rig: virtual` + `rig_file: PATH`
    if (c.rig != "virtual")
      return f.error(ErrorCode::invalid_argument, "rig_file", "give the rig file as 'rig:' alone");
    FABMARK_TRY(f.text("rig_file", c.rig));
  }
  FABMARK_TRY(f.text("layout", c.layout));
  std::string further;
  FABMARK_TRY(f.text("further_layouts", further));
  c.further_layouts = split_list(further);
  FABMARK_TRY(f.text("object", c.object));
  std::string appearance = "naive";
  FABMARK_TRY(f.text("appearance", appearance));
  if (!markers::parse_appearance(appearance, c.appearance))
    return f.error(ErrorCode::invalid_argument, "appearance", "'%s': expected naive, smoothing or covering",
                   appearance.c_str());
  FABMARK_TRY(number("rate_hz", c.rate_hz));
  FABMARK_TRY(f.integer(yaml::key_at(daemon_config_keys(), "seed"), c.seed));
  FABMARK_TRY(f.flag("compensation", c.compensation));
  FABMARK_TRY(f.text("calibration_dir", c.calibration_dir));
  FABMARK_TRY(number("hold_pose_s", c.hold_pose_s));
  FABMARK_TRY(f.text("scanout_copy", c.scanout_copy));
  FABMARK_TRY(number("scanout_copy_period_s", c.scanout_copy_period_s));
  FABMARK_TRY(f.flag("control_page", c.control_page));
  FABMARK_TRY(f.text("control_address", c.control_address));
  FABMARK_TRY(f.integer(yaml::key_at(daemon_config_keys(), "control_port"), c.control_port));
  FABMARK_TRY(f.text("control_token_file", c.control_token_file));
  FABMARK_TRY(f.text("texture_folder", c.texture_folder));
  for (auto [key, out] :
       {std::pair{"capture_cpu", &c.capture_cpu}, std::pair{"process_cpu", &c.process_cpu},
        std::pair{"capture_priority", &c.capture_priority}, std::pair{"process_priority", &c.process_priority}})
    FABMARK_TRY(f.integer(yaml::key_at(daemon_config_keys(), key), *out));
  if (c.control_address.empty())
    return f.error(ErrorCode::invalid_argument, "control_address", "an address to listen on, as 127.0.0.1 or 0.0.0.0");
  std::string texture = "rainbow";
  double specular = 0;
  FABMARK_TRY(f.text("texture", texture));
  FABMARK_TRY(number("specular", specular));
  std::optional<Eigen::Vector3f> viewer;
  if (f.has("viewer")) {
    std::array<double, 3> v{};  // finite (Fields::vector3 checks)
    FABMARK_TRY(f.vector3(yaml::key_at(daemon_config_keys(), "viewer"), v));
    viewer = Eigen::Vector3f(static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2]));
  }
  auto chosen = make_texture(texture, specular, viewer);
  if (!chosen) return f.error(chosen.status().code(), "texture", "%s", chosen.status().c_str());
  c.texture = chosen->texture;
  c.textures = chosen->library;
  return c;
}

}  // namespace fabmark::cli
