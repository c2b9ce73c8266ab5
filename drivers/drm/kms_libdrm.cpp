// SPDX-License-Identifier: MIT
// LibdrmDevice: the KmsDevice calls on libdrm. libdrm's drmMode* setters return
// -errno and its getters NULL, but both leave errno set by the failing ioctl, so
// errno is what every error below reports.
#include <drm_fourcc.h>
#include <fcntl.h>
#include <xf86drm.h>

#include <cerrno>
#include <cstring>
#include <memory>

#include "drivers/drm/kms_device.hpp"

namespace fabmark::drivers::drm {
namespace {

struct FreeResources {
  void operator()(drmModeRes* p) const { drmModeFreeResources(p); }
};
struct FreeConnector {
  void operator()(drmModeConnector* p) const { drmModeFreeConnector(p); }
};
struct FreePlaneResources {
  void operator()(drmModePlaneRes* p) const { drmModeFreePlaneResources(p); }
};
struct FreePlane {
  void operator()(drmModePlane* p) const { drmModeFreePlane(p); }
};
struct FreeProperties {
  void operator()(drmModeObjectProperties* p) const { drmModeFreeObjectProperties(p); }
};
struct FreeProperty {
  void operator()(drmModePropertyRes* p) const { drmModeFreeProperty(p); }
};
struct FreeAtomic {
  void operator()(drmModeAtomicReq* p) const { drmModeAtomicFree(p); }
};

// Looks up named properties of one KMS object; missing names stay 0.
struct PropertyQuery {
  const char* name;
  std::uint32_t* id;
  std::uint64_t* value;
};

Status object_properties(int fd, const char* path, std::uint32_t object, std::uint32_t type, PropertyQuery* q,
                         int count) {
  std::unique_ptr<drmModeObjectProperties, FreeProperties> props(drmModeObjectGetProperties(fd, object, type));
  if (!props) return sys_error(path, "drmModeObjectGetProperties", errno);
  for (std::uint32_t i = 0; i < props->count_props; ++i) {
    std::unique_ptr<drmModePropertyRes, FreeProperty> prop(drmModeGetProperty(fd, props->props[i]));
    if (!prop) return sys_error(path, "drmModeGetProperty", errno);
    for (int k = 0; k < count; ++k) {
      if (std::strcmp(prop->name, q[k].name) != 0) continue;
      if (q[k].id != nullptr) *q[k].id = prop->prop_id;
      if (q[k].value != nullptr) *q[k].value = props->prop_values[i];
    }
  }
  return Status::ok();
}

}  // namespace

Status LibdrmDevice::open(const char* path) {
  close();
  path_ = path;
  const int fd = sys_.open(path, O_RDWR | O_NONBLOCK);
  if (fd < 0) return open_error(path, errno, "video");
  fd_ = UniqueFd(sys_, fd);
  return Status::ok();
}

void LibdrmDevice::close() noexcept {
  if (mode_blob_ != 0 && fd_.valid()) drmModeDestroyPropertyBlob(fd_.get(), mode_blob_);
  mode_blob_ = 0;
  fd_.reset();
}

Result<std::uint64_t> LibdrmDevice::get_cap(std::uint64_t cap) {
  std::uint64_t value = 0;
  if (drmGetCap(fd_.get(), cap, &value) != 0) return sys_error(path(), "drmGetCap", errno);
  return value;
}

Result<KmsResources> LibdrmDevice::resources() {
  std::unique_ptr<drmModeRes, FreeResources> res(drmModeGetResources(fd_.get()));
  if (!res) {
    Status s = sys_error(path(), "drmModeGetResources", errno);
    // EOPNOTSUPP/EINVAL here: a render node or a card without KMS (no display engine).
    return s;
  }
  KmsResources r;
  r.connectors.assign(res->connectors, res->connectors + res->count_connectors);
  r.encoders.assign(res->encoders, res->encoders + res->count_encoders);
  r.crtcs.assign(res->crtcs, res->crtcs + res->count_crtcs);
  return r;
}

Result<KmsConnector> LibdrmDevice::connector(std::uint32_t id) {
  std::unique_ptr<drmModeConnector, FreeConnector> c(drmModeGetConnector(fd_.get(), id));
  if (!c) return sys_error(path(), "drmModeGetConnector", errno);
  KmsConnector k;
  k.id = c->connector_id;
  k.type = c->connector_type;
  k.type_id = c->connector_type_id;
  k.connected = c->connection == DRM_MODE_CONNECTED;
  k.encoder_id = c->encoder_id;
  k.encoders.assign(c->encoders, c->encoders + c->count_encoders);
  k.modes.assign(c->modes, c->modes + c->count_modes);
  return k;
}

Result<KmsEncoder> LibdrmDevice::encoder(std::uint32_t id) {
  drmModeEncoder* e = drmModeGetEncoder(fd_.get(), id);
  if (e == nullptr) return sys_error(path(), "drmModeGetEncoder", errno);
  KmsEncoder k{e->encoder_id, e->crtc_id, e->possible_crtcs};
  drmModeFreeEncoder(e);
  return k;
}

Result<KmsCrtc> LibdrmDevice::crtc(std::uint32_t id) {
  drmModeCrtc* c = drmModeGetCrtc(fd_.get(), id);
  if (c == nullptr) return sys_error(path(), "drmModeGetCrtc", errno);
  KmsCrtc k;
  k.id = c->crtc_id;
  k.fb_id = c->buffer_id;
  k.x = c->x;
  k.y = c->y;
  k.mode_valid = c->mode_valid != 0;
  k.mode = c->mode;
  drmModeFreeCrtc(c);
  return k;
}

Result<DumbBuffer> LibdrmDevice::create_dumb(std::uint32_t width, std::uint32_t height) {
  drm_mode_create_dumb req{};
  req.width = width;
  req.height = height;
  req.bpp = 32;
  if (drmIoctl(fd_.get(), DRM_IOCTL_MODE_CREATE_DUMB, &req) != 0)
    return sys_error(path(), "DRM_IOCTL_MODE_CREATE_DUMB", errno);
  return DumbBuffer{req.handle, req.pitch, req.size};
}

Result<std::uint64_t> LibdrmDevice::map_dumb(std::uint32_t handle) {
  drm_mode_map_dumb req{};
  req.handle = handle;
  if (drmIoctl(fd_.get(), DRM_IOCTL_MODE_MAP_DUMB, &req) != 0)
    return sys_error(path(), "DRM_IOCTL_MODE_MAP_DUMB", errno);
  return static_cast<std::uint64_t>(req.offset);
}

void LibdrmDevice::destroy_dumb(std::uint32_t handle) noexcept {
  drm_mode_destroy_dumb req{};
  req.handle = handle;
  drmIoctl(fd_.get(), DRM_IOCTL_MODE_DESTROY_DUMB, &req);  // teardown: nothing to do on failure
}

Result<std::uint32_t> LibdrmDevice::add_fb(std::uint32_t width, std::uint32_t height, std::uint32_t pitch,
                                           std::uint32_t handle) {
  const std::uint32_t handles[4] = {handle, 0, 0, 0};
  const std::uint32_t pitches[4] = {pitch, 0, 0, 0};
  const std::uint32_t offsets[4] = {0, 0, 0, 0};
  std::uint32_t fb = 0;
  if (drmModeAddFB2(fd_.get(), width, height, DRM_FORMAT_XRGB8888, handles, pitches, offsets, &fb, 0) != 0)
    return sys_error(path(), "drmModeAddFB2", errno);
  return fb;
}

void LibdrmDevice::remove_fb(std::uint32_t fb_id) noexcept { drmModeRmFB(fd_.get(), fb_id); }

Status LibdrmDevice::set_crtc(std::uint32_t crtc_id, std::uint32_t fb_id, std::uint32_t x, std::uint32_t y,
                              const std::uint32_t* connectors, int count, const drmModeModeInfo* mode) {
  if (drmModeSetCrtc(fd_.get(), crtc_id, fb_id, x, y, const_cast<std::uint32_t*>(connectors), count,
                     const_cast<drmModeModeInfo*>(mode)) != 0) {
    Status s = sys_error(path(), "drmModeSetCrtc", errno);
    // EACCES: another process (a compositor, fbcon's owner) is DRM master.
    return s.prefix("CRTC %u: ", crtc_id);
  }
  return Status::ok();
}

Status LibdrmDevice::page_flip(std::uint32_t crtc_id, std::uint32_t fb_id, std::uint64_t user_data) {
  if (drmModePageFlip(fd_.get(), crtc_id, fb_id, DRM_MODE_PAGE_FLIP_EVENT,
                      // NOLINTNEXTLINE(performance-no-int-to-ptr): libdrm carries the flip tag as a pointer
                      reinterpret_cast<void*>(static_cast<std::uintptr_t>(user_data))) != 0) {
    // EBUSY: a flip is still queued on this CRTC (mapped to ErrorCode::busy).
    Status s = sys_error(path(), "drmModePageFlip", errno);
    return s.prefix("CRTC %u: ", crtc_id);
  }
  return Status::ok();
}

Status LibdrmDevice::enable_atomic() {
  if (drmSetClientCap(fd_.get(), DRM_CLIENT_CAP_ATOMIC, 1) != 0)
    return sys_error(path(), "drmSetClientCap(DRM_CLIENT_CAP_ATOMIC)", errno);
  return Status::ok();
}

Result<AtomicPipe> LibdrmDevice::atomic_pipe(std::uint32_t crtc_id, std::uint32_t connector_id) {
  auto res = resources();
  if (!res) return res.status();
  int crtc_index = -1;
  for (std::size_t i = 0; i < res->crtcs.size(); ++i) {
    if (res->crtcs[i] == crtc_id) crtc_index = static_cast<int>(i);
  }
  if (crtc_index < 0) return Status::error(ErrorCode::not_found, "%s: CRTC %u not in the resources", path(), crtc_id);

  AtomicPipe p;
  p.crtc = crtc_id;
  p.connector = connector_id;
  std::unique_ptr<drmModePlaneRes, FreePlaneResources> planes(drmModeGetPlaneResources(fd_.get()));
  if (!planes) return sys_error(path(), "drmModeGetPlaneResources", errno);
  for (std::uint32_t i = 0; i < planes->count_planes && p.plane == 0; ++i) {
    std::unique_ptr<drmModePlane, FreePlane> plane(drmModeGetPlane(fd_.get(), planes->planes[i]));
    if (!plane) return sys_error(path(), "drmModeGetPlane", errno);
    if ((plane->possible_crtcs & (1u << crtc_index)) == 0) continue;
    std::uint64_t type = ~0ull;
    PropertyQuery q[] = {{"type", nullptr, &type}};
    FABMARK_TRY(object_properties(fd_.get(), path(), plane->plane_id, DRM_MODE_OBJECT_PLANE, q, 1));
    if (type == DRM_PLANE_TYPE_PRIMARY) p.plane = plane->plane_id;
  }
  if (p.plane == 0) return Status::error(ErrorCode::unsupported, "%s: no primary plane for CRTC %u", path(), crtc_id);
  PropertyQuery plane_q[] = {{"FB_ID", &p.plane_fb_id, nullptr},   {"CRTC_ID", &p.plane_crtc_id, nullptr},
                             {"SRC_X", &p.plane_src_x, nullptr},   {"SRC_Y", &p.plane_src_y, nullptr},
                             {"SRC_W", &p.plane_src_w, nullptr},   {"SRC_H", &p.plane_src_h, nullptr},
                             {"CRTC_X", &p.plane_crtc_x, nullptr}, {"CRTC_Y", &p.plane_crtc_y, nullptr},
                             {"CRTC_W", &p.plane_crtc_w, nullptr}, {"CRTC_H", &p.plane_crtc_h, nullptr}};
  FABMARK_TRY(object_properties(fd_.get(), path(), p.plane, DRM_MODE_OBJECT_PLANE, plane_q, 10));
  PropertyQuery crtc_q[] = {{"MODE_ID", &p.crtc_mode_id, nullptr}, {"ACTIVE", &p.crtc_active, nullptr}};
  FABMARK_TRY(object_properties(fd_.get(), path(), crtc_id, DRM_MODE_OBJECT_CRTC, crtc_q, 2));
  PropertyQuery conn_q[] = {{"CRTC_ID", &p.connector_crtc_id, nullptr}};
  FABMARK_TRY(object_properties(fd_.get(), path(), connector_id, DRM_MODE_OBJECT_CONNECTOR, conn_q, 1));
  if (p.plane_fb_id == 0 || p.crtc_mode_id == 0 || p.connector_crtc_id == 0 || p.plane_src_w == 0)
    return Status::error(ErrorCode::unsupported, "%s: atomic properties missing on plane %u / CRTC %u", path(), p.plane,
                         crtc_id);
  return p;
}

Status LibdrmDevice::atomic_commit(const AtomicPipe& p, std::uint32_t fb_id, const drmModeModeInfo* mode,
                                   std::uint64_t user_data) {
  if (mode == nullptr) return atomic_flip_writeback(p, fb_id, user_data, 0, nullptr);
  std::unique_ptr<drmModeAtomicReq, FreeAtomic> req(drmModeAtomicAlloc());
  if (!req) return Status::error(ErrorCode::io_error, "%s: drmModeAtomicAlloc: out of memory", path());
  drmModeAtomicReq* r = req.get();
  std::uint32_t flags = DRM_MODE_ATOMIC_NONBLOCK | DRM_MODE_PAGE_FLIP_EVENT;
  std::uint32_t new_blob = 0;
  if (mode != nullptr) {
    if (drmModeCreatePropertyBlob(fd_.get(), mode, sizeof *mode, &new_blob) != 0)
      return sys_error(path(), "drmModeCreatePropertyBlob", errno);
    const std::uint64_t w = mode->hdisplay, h = mode->vdisplay;
    drmModeAtomicAddProperty(r, p.crtc, p.crtc_mode_id, new_blob);
    drmModeAtomicAddProperty(r, p.crtc, p.crtc_active, 1);
    drmModeAtomicAddProperty(r, p.connector, p.connector_crtc_id, p.crtc);
    // The writeback connector rides on the CRTC from the modeset on, so that a
    // copy later is a plain page flip with a framebuffer on it, not a modeset.
    if (p.writeback != 0) drmModeAtomicAddProperty(r, p.writeback, p.writeback_crtc_id, p.crtc);
    drmModeAtomicAddProperty(r, p.plane, p.plane_crtc_id, p.crtc);
    // SRC_* are 16.16 fixed point, CRTC_* whole pixels.
    drmModeAtomicAddProperty(r, p.plane, p.plane_src_x, 0);
    drmModeAtomicAddProperty(r, p.plane, p.plane_src_y, 0);
    drmModeAtomicAddProperty(r, p.plane, p.plane_src_w, w << 16);
    drmModeAtomicAddProperty(r, p.plane, p.plane_src_h, h << 16);
    drmModeAtomicAddProperty(r, p.plane, p.plane_crtc_x, 0);
    drmModeAtomicAddProperty(r, p.plane, p.plane_crtc_y, 0);
    drmModeAtomicAddProperty(r, p.plane, p.plane_crtc_w, w);
    drmModeAtomicAddProperty(r, p.plane, p.plane_crtc_h, h);
    // A modeset blocks until it is on screen; no event then.
    flags = DRM_MODE_ATOMIC_ALLOW_MODESET;
  }
  drmModeAtomicAddProperty(r, p.plane, p.plane_fb_id, fb_id);
  // NOLINTNEXTLINE(performance-no-int-to-ptr): libdrm carries the flip tag as a pointer
  if (drmModeAtomicCommit(fd_.get(), r, flags, reinterpret_cast<void*>(static_cast<std::uintptr_t>(user_data))) != 0) {
    const int err = errno;
    if (new_blob != 0) drmModeDestroyPropertyBlob(fd_.get(), new_blob);
    return sys_error(path(), mode != nullptr ? "drmModeAtomicCommit(ALLOW_MODESET)" : "drmModeAtomicCommit", err);
  }
  if (new_blob != 0) {
    if (mode_blob_ != 0) drmModeDestroyPropertyBlob(fd_.get(), mode_blob_);
    mode_blob_ = new_blob;
  }
  return Status::ok();
}

Status LibdrmDevice::atomic_flip_writeback(const AtomicPipe& p, std::uint32_t fb_id, std::uint64_t user_data,
                                           std::uint32_t writeback_fb, std::int32_t* out_fence) {
  // A page flip: the plane's framebuffer, and with a writeback the connector's
  // framebuffer and fence pointer. libdrm's drmModeAtomicCommit copies and sorts
  // its request on the heap at every call, so the flip goes to the ioctl directly
  // with its arrays on the stack: nothing is allocated per frame.
  const bool copy = writeback_fb != 0;
  if (copy && (p.writeback == 0 || out_fence == nullptr))
    return Status::error(ErrorCode::invalid_argument, "%s: no writeback connector attached to CRTC %u", path(), p.crtc);
  std::uint32_t objects[2] = {p.plane, p.writeback};
  std::uint32_t counts[2] = {1, 2};
  std::uint32_t props[3] = {p.plane_fb_id, p.writeback_fb_id, p.writeback_out_fence_ptr};
  std::uint64_t values[3] = {fb_id, writeback_fb, reinterpret_cast<std::uintptr_t>(out_fence)};
  if (copy) *out_fence = -1;
  drm_mode_atomic atomic{};
  atomic.flags = DRM_MODE_ATOMIC_NONBLOCK | DRM_MODE_PAGE_FLIP_EVENT;
  atomic.count_objs = copy ? 2 : 1;
  atomic.objs_ptr = reinterpret_cast<std::uintptr_t>(objects);
  atomic.count_props_ptr = reinterpret_cast<std::uintptr_t>(counts);
  atomic.props_ptr = reinterpret_cast<std::uintptr_t>(props);
  atomic.prop_values_ptr = reinterpret_cast<std::uintptr_t>(values);
  atomic.user_data = user_data;
  if (drmIoctl(fd_.get(), DRM_IOCTL_MODE_ATOMIC, &atomic) != 0)
    return sys_error(
        path(), copy ? "DRM_IOCTL_MODE_ATOMIC (page flip with writeback)" : "DRM_IOCTL_MODE_ATOMIC (page flip)", errno);
  return Status::ok();
}

Status LibdrmDevice::attach_writeback(AtomicPipe& p) {
  if (drmSetClientCap(fd_.get(), DRM_CLIENT_CAP_WRITEBACK_CONNECTORS, 1) != 0)
    return sys_error(path(), "drmSetClientCap(DRM_CLIENT_CAP_WRITEBACK_CONNECTORS)", errno);
  auto res = resources();  // now with the writeback connectors listed
  if (!res) return res.status();
  int crtc_index = -1;
  for (std::size_t i = 0; i < res->crtcs.size(); ++i) {
    if (res->crtcs[i] == p.crtc) crtc_index = static_cast<int>(i);
  }
  for (const std::uint32_t id : res->connectors) {
    auto c = connector(id);
    if (!c) return c.status();
    if (c->type != DRM_MODE_CONNECTOR_WRITEBACK) continue;
    bool reaches = false;
    for (const std::uint32_t e : c->encoders) {
      auto enc = encoder(e);
      if (enc && crtc_index >= 0 && (enc->possible_crtcs & (1u << crtc_index)) != 0) reaches = true;
    }
    if (!reaches) continue;
    AtomicPipe q = p;
    q.writeback = id;
    PropertyQuery wb_q[] = {{"CRTC_ID", &q.writeback_crtc_id, nullptr},
                            {"WRITEBACK_FB_ID", &q.writeback_fb_id, nullptr},
                            {"WRITEBACK_OUT_FENCE_PTR", &q.writeback_out_fence_ptr, nullptr}};
    FABMARK_TRY(object_properties(fd_.get(), path(), id, DRM_MODE_OBJECT_CONNECTOR, wb_q, 3));
    if (q.writeback_crtc_id == 0 || q.writeback_fb_id == 0 || q.writeback_out_fence_ptr == 0)
      return Status::error(ErrorCode::unsupported, "%s: writeback connector %u lacks its atomic properties", path(),
                           id);
    p = q;
    return Status::ok();
  }
  return Status::error(ErrorCode::unsupported, "%s: no writeback connector can take CRTC %u", path(), p.crtc);
}

Result<int> LibdrmDevice::read_flips(FlipEvent* out, int capacity) {
  // The event stream is a sequence of drm_event headers each followed by its body;
  // one read() returns whole events only.
  alignas(8) char buffer[1024];
  const ssize_t n = sys_.read(fd_.get(), buffer, sizeof buffer);
  if (n < 0) {
    if (errno == EAGAIN) return 0;
    return sys_error(path(), "read(DRM events)", errno);
  }
  int count = 0;
  for (ssize_t at = 0; at + static_cast<ssize_t>(sizeof(drm_event)) <= n;) {
    drm_event head{};
    std::memcpy(&head, buffer + at, sizeof head);
    if (head.length < sizeof head || at + static_cast<ssize_t>(head.length) > n) break;
    if (head.type == DRM_EVENT_FLIP_COMPLETE && head.length >= sizeof(drm_event_vblank) && count < capacity) {
      drm_event_vblank v{};
      std::memcpy(&v, buffer + at, sizeof v);
      out[count].crtc_id = v.crtc_id;
      out[count].sequence = v.sequence;
      out[count].vblank_ns = static_cast<MonoNs>(v.tv_sec) * 1'000'000'000 + static_cast<MonoNs>(v.tv_usec) * 1000;
      out[count].user_data = v.user_data;
      ++count;
    }
    at += head.length;
  }
  return count;
}

}  // namespace fabmark::drivers::drm
