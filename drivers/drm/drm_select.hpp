// SPDX-License-Identifier: MIT
// Choosing the connector, mode and CRTC from the config, the way drm-howto's
// modeset_find_crtc() does: keep the connector's current encoder and CRTC when it
// has one (no needless modeset), else the first CRTC an encoder can drive.
#pragma once

#include <string>
#include <vector>

#include "drivers/drm/drm_config.hpp"
#include "drivers/drm/kms_device.hpp"

namespace fabmark::drivers::drm {

// "HDMI-A-1", "Virtual-1": the kernel's connector type name and type index.
std::string connector_name(const KmsConnector& c);

// Index into `connectors` of the one the config names (or the first connected).
Result<int> pick_connector(const std::vector<KmsConnector>& connectors, const DrmConfig& config, const char* path);
Result<drmModeModeInfo> pick_mode(const KmsConnector& connector, const DrmConfig& config, const char* path);
Result<std::uint32_t> pick_crtc(KmsDevice& kms, const KmsResources& res, const KmsConnector& connector);

// Refresh rate of a mode in Hz, from its pixel clock (vrefresh is rounded).
double refresh_hz(const drmModeModeInfo& mode);

}  // namespace fabmark::drivers::drm
