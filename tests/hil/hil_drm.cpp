// SPDX-License-Identifier: MIT
// Bench test of drivers/drm on vkms: modeset on the preferred mode, page flips
// paced by flip events (atomic, then forced legacy), vblank timestamps at the
// mode's rate, what is presented read back through vkms' writeback connector,
// and the CRTC switched off again when the projector closes.
#include <drm_fourcc.h>
#include <poll.h>
#include <sys/mman.h>
#include <unistd.h>
#include <xf86drm.h>
#include <xf86drmMode.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "drivers/drm/drm_projector.hpp"
#include "tests/hil/hil_check.hpp"

namespace {

using fabmark::MonoNs;
using fabmark::ms_to_ns;
using fabmark::ns_to_ms;
using fabmark::drivers::RealSys;
using fabmark::drivers::drm::DrmConfig;
using fabmark::drivers::drm::DrmProjector;
using fabmark::drivers::drm::LibdrmDevice;

constexpr const char* kCard = "/dev/dri/card0";

std::uint32_t pattern(int x, int y, int frame) {
  return static_cast<std::uint32_t>(((x + frame) & 0xff) << 16 | (y & 0xff) << 8 | ((x ^ y) & 0xff));
}

void paint(const fabmark::hal::BackBuffer& b, int frame) {
  for (int y = 0; y < b.height; ++y) {
    auto* px = reinterpret_cast<std::uint32_t*>(b.line(y));
    for (int x = 0; x < b.width; ++x) px[x] = pattern(x, y, frame);
  }
}

// Flips `count` frames; returns the vblank intervals in ms.
std::vector<double> flip(fabmark::hil::Checks& c, RealSys& sys, DrmProjector& p, int count, int first_frame) {
  std::vector<double> gaps;
  MonoNs last = 0;
  for (int i = 0; i < count; ++i) {
    auto b = p.acquire();
    if (!c.expect(bool(b), "acquire %d: %s", i, b ? "ok" : b.status().c_str())) break;
    paint(*b, first_frame + i);
    fabmark::Status s = p.present(*b);
    if (s) s = p.wait_vblank(sys.now_ns() + ms_to_ns(1000));
    if (!c.expect(bool(s), "flip %d: %s", i, s ? "ok" : s.c_str())) break;
    if (last != 0) gaps.push_back(ns_to_ms(p.last_vblank_ns() - last));
    last = p.last_vblank_ns();
  }
  return gaps;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

std::uint32_t property(int fd, std::uint32_t object, std::uint32_t type, const char* name) {
  drmModeObjectProperties* props = drmModeObjectGetProperties(fd, object, type);
  std::uint32_t id = 0;
  for (std::uint32_t i = 0; props && i < props->count_props && id == 0; ++i) {
    drmModePropertyRes* p = drmModeGetProperty(fd, props->props[i]);
    if (p && std::strcmp(p->name, name) == 0) id = p->prop_id;
    drmModeFreeProperty(p);
  }
  drmModeFreeObjectProperties(props);
  return id;
}

// Reads back the frame on screen through the writeback connector (test scaffolding:
// raw libdrm on the projector's own master fd) and compares it with `frame`.
void writeback(fabmark::hil::Checks& c, int fd, const DrmProjector& p, int frame) {
  const bool cap = drmSetClientCap(fd, DRM_CLIENT_CAP_WRITEBACK_CONNECTORS, 1) == 0;
  if (!c.expect(cap, "writeback cap: %s", cap ? "set" : std::strerror(errno))) return;
  drmModeRes* res = drmModeGetResources(fd);
  std::uint32_t wb = 0;
  for (int i = 0; res && i < res->count_connectors && wb == 0; ++i) {
    drmModeConnector* conn = drmModeGetConnector(fd, res->connectors[i]);
    if (conn && conn->connector_type == DRM_MODE_CONNECTOR_WRITEBACK) wb = conn->connector_id;
    drmModeFreeConnector(conn);
  }
  drmModeFreeResources(res);
  if (!c.expect(wb != 0, "writeback connector found")) return;
  const auto mode = p.mode();
  drm_mode_create_dumb create{};
  create.width = static_cast<std::uint32_t>(mode.width);
  create.height = static_cast<std::uint32_t>(mode.height);
  create.bpp = 32;
  if (!c.expect(drmIoctl(fd, DRM_IOCTL_MODE_CREATE_DUMB, &create) == 0, "writeback dumb buffer")) return;
  const std::uint32_t handles[4] = {create.handle}, pitches[4] = {create.pitch}, offsets[4] = {0};
  std::uint32_t fb = 0;
  if (!c.expect(
          drmModeAddFB2(fd, create.width, create.height, DRM_FORMAT_XRGB8888, handles, pitches, offsets, &fb, 0) == 0,
          "writeback framebuffer"))
    return;
  std::int32_t fence = -1;  // the kernel writes an s32 through WRITEBACK_OUT_FENCE_PTR
  drmModeAtomicReq* req = drmModeAtomicAlloc();
  drmModeAtomicAddProperty(req, wb, property(fd, wb, DRM_MODE_OBJECT_CONNECTOR, "CRTC_ID"), p.crtc_id());
  drmModeAtomicAddProperty(req, wb, property(fd, wb, DRM_MODE_OBJECT_CONNECTOR, "WRITEBACK_FB_ID"), fb);
  drmModeAtomicAddProperty(req, wb, property(fd, wb, DRM_MODE_OBJECT_CONNECTOR, "WRITEBACK_OUT_FENCE_PTR"),
                           reinterpret_cast<std::uint64_t>(&fence));
  const int r = drmModeAtomicCommit(fd, req, DRM_MODE_ATOMIC_ALLOW_MODESET, nullptr);
  drmModeAtomicFree(req);
  if (!c.expect(r == 0, "writeback commit: %s", r == 0 ? "ok" : std::strerror(errno))) return;
  pollfd pf{fence, POLLIN, 0};
  const bool signalled = fence >= 0 && poll(&pf, 1, 5000) == 1;
  if (fence >= 0) close(fence);
  if (!c.expect(signalled, "writeback fence signalled")) return;
  drm_mode_map_dumb map{};
  map.handle = create.handle;
  if (!c.expect(drmIoctl(fd, DRM_IOCTL_MODE_MAP_DUMB, &map) == 0, "map writeback buffer")) return;
  void* px = mmap(nullptr, create.size, PROT_READ, MAP_SHARED, fd, static_cast<off_t>(map.offset));
  if (!c.expect(px != MAP_FAILED, "mmap writeback buffer")) return;
  long same = 0, total = 0;
  for (int y = 0; y < mode.height; y += 7) {
    const auto* line = reinterpret_cast<const std::uint32_t*>(static_cast<const char*>(px) + y * create.pitch);
    for (int x = 0; x < mode.width; x += 5, ++total) same += (line[x] & 0xffffff) == pattern(x, y, frame);
  }
  munmap(px, create.size);
  // Detach writeback again so later commits do not keep vkms' composer running.
  req = drmModeAtomicAlloc();
  drmModeAtomicAddProperty(req, wb, property(fd, wb, DRM_MODE_OBJECT_CONNECTOR, "CRTC_ID"), 0);
  const int detached = drmModeAtomicCommit(fd, req, DRM_MODE_ATOMIC_ALLOW_MODESET, nullptr);
  c.expect(detached == 0, "writeback detached: %s", detached == 0 ? "ok" : std::strerror(errno));
  drmModeAtomicFree(req);
  drmModeRmFB(fd, fb);
  drm_mode_destroy_dumb destroy{};
  destroy.handle = create.handle;
  drmIoctl(fd, DRM_IOCTL_MODE_DESTROY_DUMB, &destroy);
  c.expect(same == total, "presented frame read back through writeback: %ld of %ld sampled pixels equal", same, total);
}

// What CRTC 0 shows, as another client sees it (fbdev's console, or nothing).
struct CrtcView {
  bool ok = false;
  std::uint32_t fb = 0;
  bool mode_valid = false;
  std::string mode;
  bool operator==(const CrtcView& o) const {
    return ok && o.ok && fb == o.fb && mode_valid == o.mode_valid && mode == o.mode;
  }
};

// Read through a descriptor the test keeps open the whole time: the projector's
// close is then not the card's last close, so fbdev emulation does not restore
// its console on its own and only the projector's restore is what is seen.
CrtcView probe(int fd) {
  CrtcView v;
  drmModeRes* res = drmModeGetResources(fd);
  drmModeCrtc* crtc = res && res->count_crtcs > 0 ? drmModeGetCrtc(fd, res->crtcs[0]) : nullptr;
  if (crtc) v = {true, crtc->buffer_id, crtc->mode_valid != 0, crtc->mode.name};
  drmModeFreeCrtc(crtc);
  drmModeFreeResources(res);
  return v;
}

}  // namespace

int main() {
  fabmark::hil::Checks c("drm");
  RealSys sys;
  LibdrmDevice observer(sys);
  if (!c.expect(bool(observer.open(kCard)), "observer open %s", kCard)) return c.finish();
  // The first opener is made DRM master; hand that on so the projector gets it.
  c.expect(drmDropMaster(observer.fd()) == 0, "observer drops DRM master");
  const CrtcView before = probe(observer.fd());
  c.note("CRTC before: fb %u, mode %s", before.fb, before.mode_valid ? before.mode.c_str() : "(none)");
  {
    LibdrmDevice kms(sys);
    DrmConfig legacy;
    legacy.allow_atomic = false;
    legacy.buffers = 3;
    auto p = DrmProjector::open(sys, kms, legacy);
    if (c.expect(bool(p), "open legacy: %s", p ? "ok" : p.status().c_str())) {
      c.expect(!(*p)->atomic(), "legacy SETCRTC + PAGE_FLIP");
      const auto gaps = flip(c, sys, **p, 20, 100);
      c.note("legacy: %zu flip intervals, median %.3f ms", gaps.size(), median(gaps));
      c.expect(gaps.size() == 19, "19 vblank intervals");
    }
  }
  c.expect(probe(observer.fd()) == before, "previous CRTC restored after the legacy session");
  {
    LibdrmDevice kms(sys);
    auto p = DrmProjector::open(sys, kms, DrmConfig{});
    if (!c.expect(bool(p), "open %s: %s", kCard, p ? "ok" : p.status().c_str())) return c.finish();
    const auto m = (*p)->mode();
    c.expect(m.width == 1024 && m.height == 768, "preferred mode %dx%d@%.2f", m.width, m.height, m.refresh_hz);
    c.expect((*p)->atomic(), "atomic commits on vkms");
    const auto gaps = flip(c, sys, **p, 60, 0);
    const double expect_ms = 1000.0 / m.refresh_hz;
    c.note("atomic: %zu flip intervals, median %.3f ms (mode %.3f ms), missed vblanks %llu", gaps.size(), median(gaps),
           expect_ms, static_cast<unsigned long long>((*p)->stats().missed_vblanks));
    c.expect(gaps.size() == 59, "59 vblank intervals");
    c.expect(std::all_of(gaps.begin(), gaps.end(), [](double g) { return g > 0; }), "vblank stamps increasing");
    // Every gap is a whole number of refresh periods (stamps on the vblank grid);
    // the periods beyond the first are exactly what the driver counted as missed.
    bool on_grid = true;
    unsigned long long skipped = 0;
    for (double g : gaps) {
      const double periods = g / expect_ms;
      const long k = std::lround(periods);
      on_grid = on_grid && k >= 1 && std::abs(periods - static_cast<double>(k)) < 0.1;
      skipped += static_cast<unsigned long long>(std::max(0L, k - 1));
    }
    c.expect(on_grid, "flip intervals are whole refresh periods of %.3f ms (median %.3f ms)", expect_ms, median(gaps));
    c.expect(skipped == (*p)->stats().missed_vblanks, "missed vblanks %llu match the stamps (%llu)",
             static_cast<unsigned long long>((*p)->stats().missed_vblanks), skipped);
    writeback(c, kms.fd(), **p, 59);
  }
  c.expect(probe(observer.fd()) == before, "previous CRTC restored after the atomic session");
  return c.finish();
}
