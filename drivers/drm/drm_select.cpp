// SPDX-License-Identifier: MIT
#include "drivers/drm/drm_select.hpp"

#include <cmath>
#include <cstdio>

namespace fabmark::drivers::drm {

std::string connector_name(const KmsConnector& c) {
  const char* type = drmModeGetConnectorTypeName(c.type);
  char text[64];
  std::snprintf(text, sizeof text, "%s-%u", type != nullptr ? type : "Unknown", c.type_id);
  return text;
}

Result<int> pick_connector(const std::vector<KmsConnector>& connectors, const DrmConfig& config, const char* path) {
  std::string seen;
  for (std::size_t i = 0; i < connectors.size(); ++i) {
    const auto& c = connectors[i];
    const std::string name = connector_name(c);
    seen += (seen.empty() ? "" : ", ") + name + (c.connected ? "" : " (disconnected)");
    if (!config.connector.empty() && name != config.connector) continue;
    if (!c.connected) {
      if (!config.connector.empty())
        return Status::error(ErrorCode::not_found, "%s: connector %s has no display attached", path, name.c_str());
      continue;
    }
    if (c.modes.empty()) {
      if (!config.connector.empty())
        return Status::error(ErrorCode::not_found, "%s: connector %s reports no modes", path, name.c_str());
      continue;
    }
    return static_cast<int>(i);
  }
  if (!config.connector.empty())
    return Status::error(ErrorCode::not_found, "%s: no connector named %s (card has: %s)", path,
                         config.connector.c_str(), seen.c_str());
  return Status::error(ErrorCode::not_found, "%s: no connected connector with modes (card has: %s)", path,
                       seen.empty() ? "none" : seen.c_str());
}

double refresh_hz(const drmModeModeInfo& m) {
  if (m.htotal == 0 || m.vtotal == 0) return m.vrefresh;
  double hz = m.clock * 1000.0 / (static_cast<double>(m.htotal) * m.vtotal);
  if ((m.flags & DRM_MODE_FLAG_INTERLACE) != 0) hz *= 2.0;
  if ((m.flags & DRM_MODE_FLAG_DBLSCAN) != 0) hz /= 2.0;
  return hz;
}

Result<drmModeModeInfo> pick_mode(const KmsConnector& connector, const DrmConfig& config, const char* path) {
  if (config.width == 0 && config.height == 0) {
    for (const auto& m : connector.modes) {
      if ((m.type & DRM_MODE_TYPE_PREFERRED) != 0) return m;
    }
    return connector.modes.front();  // the kernel lists the best mode first
  }
  for (const auto& m : connector.modes) {
    if (m.hdisplay != config.width || m.vdisplay != config.height) continue;
    if (config.refresh_hz > 0 && std::abs(refresh_hz(m) - config.refresh_hz) > 0.5) continue;
    return m;
  }
  std::string modes;
  for (std::size_t i = 0; i < connector.modes.size() && i < 8; ++i) {
    char t[32];
    std::snprintf(t, sizeof t, "%s%ux%u@%.0f", i == 0 ? "" : " ", connector.modes[i].hdisplay,
                  connector.modes[i].vdisplay, refresh_hz(connector.modes[i]));
    modes += t;
  }
  return Status::error(ErrorCode::not_found, "%s: %s has no mode %dx%d@%.0f (offers %s)", path,
                       connector_name(connector).c_str(), config.width, config.height, config.refresh_hz,
                       modes.c_str());
}

Result<std::uint32_t> pick_crtc(KmsDevice& kms, const KmsResources& res, const KmsConnector& connector) {
  if (connector.encoder_id != 0) {
    auto enc = kms.encoder(connector.encoder_id);
    if (enc && enc->crtc_id != 0) return enc->crtc_id;
  }
  for (const std::uint32_t encoder_id : connector.encoders) {
    auto enc = kms.encoder(encoder_id);
    if (!enc) return enc.status();
    for (std::size_t i = 0; i < res.crtcs.size() && i < 32; ++i) {
      if ((enc->possible_crtcs & (1u << i)) != 0) return res.crtcs[i];
    }
  }
  return Status::error(ErrorCode::not_found, "%s: no CRTC can drive connector %s", kms.path(),
                       connector_name(connector).c_str());
}

}  // namespace fabmark::drivers::drm
