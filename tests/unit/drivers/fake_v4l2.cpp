// SPDX-License-Identifier: MIT
#include "tests/unit/drivers/fake_v4l2.hpp"

#include <sys/mman.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace fabmark::drivers::test {

using ::testing::_;
using ::testing::Invoke;

FakeV4l2::FakeV4l2() {
  v4l2_queryctrl ae{};
  ae.id = V4L2_CID_EXPOSURE_AUTO;
  ae.type = V4L2_CTRL_TYPE_MENU;
  ae.maximum = 3;
  std::strcpy(reinterpret_cast<char*>(ae.name), "Auto Exposure");
  controls[ae.id] = ae;
  v4l2_queryctrl ex{};
  ex.id = V4L2_CID_EXPOSURE_ABSOLUTE;
  ex.minimum = 1;
  ex.maximum = 10000;
  std::strcpy(reinterpret_cast<char*>(ex.name), "Exposure Time, Absolute");
  controls[ex.id] = ex;
}

int FakeV4l2::open(const char* p, int /*flags*/) {
  ++opens;
  if (!present || path != p) {
    errno = ENOENT;
    return -1;
  }
  ++open_fds;
  fd_gen_[next_fd_] = fd_generation_;
  return next_fd_++;
}

int FakeV4l2::close(int fd) {
  if (fd_gen_.erase(fd) == 0) {
    errno = EBADF;
    return -1;
  }
  --open_fds;
  if (open_fds == 0) {  // the last close stops the stream, as vb2's release does
    streaming = false;
    stream_broken = false;
  }
  return 0;
}

void FakeV4l2::capture_one() {
  if (static_cast<std::size_t>(ready) >= queued.size()) {
    ++sequence;  // no buffer to fill: the kernel drops the frame
    return;
  }
  auto& mem = memory_[queued[static_cast<std::size_t>(ready)]];
  std::fill(mem.begin(), mem.end(), static_cast<std::byte>(sequence & 0xff));
  ++ready;
}

int FakeV4l2::ioctl(int fd, unsigned long request, void* arg) {
  if (fd_gen_.count(fd) == 0) {
    errno = EBADF;
    return -1;
  }
  if (!present || fd_gen_[fd] != fd_generation_) {
    errno = ENODEV;
    return -1;
  }
  if (auto f = fail_.find(request); f != fail_.end()) {
    errno = f->second;
    fail_.erase(f);
    return -1;
  }
  switch (request) {
    case VIDIOC_QUERYCAP: {
      auto* c = static_cast<v4l2_capability*>(arg);
      *c = {};
      std::strncpy(reinterpret_cast<char*>(c->card), card.c_str(), sizeof c->card - 1);
      c->capabilities = caps | V4L2_CAP_DEVICE_CAPS;
      c->device_caps = caps;
      return 0;
    }
    case VIDIOC_ENUM_FMT: {
      auto* d = static_cast<v4l2_fmtdesc*>(arg);
      if (d->index >= formats.size()) return errno = EINVAL, -1;
      d->pixelformat = formats[d->index];
      return 0;
    }
    case VIDIOC_S_FMT: {
      auto* f = static_cast<v4l2_format*>(arg);
      auto& pix = f->fmt.pix;
      if (std::find(formats.begin(), formats.end(), pix.pixelformat) == formats.end()) pix.pixelformat = formats[0];
      pix.width = std::min<std::uint32_t>(pix.width, static_cast<std::uint32_t>(max_width));
      const std::uint32_t bpp = pix.pixelformat == V4L2_PIX_FMT_GREY ? 1 : 2;
      pix.bytesperline = pix.width * bpp;
      pix.sizeimage = pix.bytesperline * pix.height;
      width = pix.width;
      height = pix.height;
      pixelformat = pix.pixelformat;
      sizeimage_ = pix.sizeimage;
      return 0;
    }
    case VIDIOC_G_PARM:
    case VIDIOC_S_PARM: {
      auto* p = static_cast<v4l2_streamparm*>(arg);
      if (!has_timeperframe) {
        errno = ENOTTY;
        return -1;
      }
      if (request == VIDIOC_S_PARM) {
        timeperframe = p->parm.capture.timeperframe;
        frame_interval_ns = static_cast<MonoNs>(1e9 * timeperframe.numerator / timeperframe.denominator);
      }
      p->parm.capture.capability = V4L2_CAP_TIMEPERFRAME;
      p->parm.capture.timeperframe = timeperframe;
      return 0;
    }
    case VIDIOC_QUERYCTRL: {
      auto* q = static_cast<v4l2_queryctrl*>(arg);
      if ((q->id & V4L2_CTRL_FLAG_NEXT_CTRL) != 0) {
        auto it = controls.upper_bound(q->id & ~V4L2_CTRL_FLAG_NEXT_CTRL);
        if (it == controls.end()) break;
        *q = it->second;
        return 0;
      }
      auto it = controls.find(q->id);
      if (it == controls.end()) break;
      *q = it->second;
      return 0;
    }
    case VIDIOC_S_CTRL: {
      auto* c = static_cast<v4l2_control*>(arg);
      if (controls.count(c->id) == 0) break;
      control_values[c->id] = c->value;
      return 0;
    }
    case VIDIOC_REQBUFS: {
      auto* r = static_cast<v4l2_requestbuffers*>(arg);
      r->count = std::min<std::uint32_t>(r->count, static_cast<std::uint32_t>(max_buffers));
      buffer_count_ = static_cast<int>(r->count);
      memory_.assign(r->count, std::vector<std::byte>(sizeimage_));
      queued.clear();
      ready = 0;
      return 0;
    }
    case VIDIOC_QUERYBUF: {
      auto* b = static_cast<v4l2_buffer*>(arg);
      if (static_cast<int>(b->index) >= buffer_count_) break;
      b->length = sizeimage_;
      b->m.offset = b->index * 4096;
      return 0;
    }
    case VIDIOC_QBUF: {
      auto* b = static_cast<v4l2_buffer*>(arg);
      if (stream_broken) {  // vb2_core_qbuf() on a queue with q->error set
        errno = EIO;
        return -1;
      }
      if (static_cast<int>(b->index) >= buffer_count_ ||
          std::find(queued.begin(), queued.end(), b->index) != queued.end())
        break;
      queued.push_back(b->index);
      return 0;
    }
    case VIDIOC_DQBUF: {
      auto* b = static_cast<v4l2_buffer*>(arg);
      if (stream_broken) {  // vb2_queue_error(): every DQBUF fails until the stream is stopped
        errno = EIO;
        return -1;
      }
      if (!streaming || ready == 0) {
        errno = EAGAIN;
        return -1;
      }
      b->index = queued.front();
      queued.erase(queued.begin());
      --ready;
      b->sequence = sequence++;
      b->flags = buffer_flags;
      b->bytesused = sizeimage_;
      b->timestamp.tv_sec = clock_ns / 1'000'000'000;
      b->timestamp.tv_usec = (clock_ns % 1'000'000'000) / 1000;
      return 0;
    }
    case VIDIOC_STREAMON: streaming = true; return 0;
    case VIDIOC_STREAMOFF:
      streaming = false;
      stream_broken = false;
      queued.clear();
      ready = 0;
      return 0;
    default: errno = ENOTTY; return -1;
  }
  errno = EINVAL;
  return -1;
}

int FakeV4l2::poll(pollfd* fds, nfds_t /*count*/, int timeout_ms) {
  if (!present || fd_gen_[fds[0].fd] != fd_generation_) {
    fds[0].revents = POLLERR | POLLHUP;
    return 1;
  }
  if (ready > 0) {
    fds[0].revents = POLLIN;
    return 1;
  }
  if (stalled || !streaming || frame_interval_ns > static_cast<MonoNs>(timeout_ms) * 1'000'000) {
    clock_ns += static_cast<MonoNs>(timeout_ms) * 1'000'000;
    fds[0].revents = 0;
    return 0;
  }
  clock_ns += frame_interval_ns;
  capture_one();
  fds[0].revents = ready > 0 ? POLLIN : 0;
  return ready > 0 ? 1 : 0;
}

ssize_t FakeV4l2::read(int /*fd*/, void* /*buffer*/, std::size_t /*size*/) {
  errno = EINVAL;
  return -1;
}

void* FakeV4l2::mmap(std::size_t length, int /*prot*/, int /*flags*/, int fd, off_t offset) {
  if (!present || fd_gen_.count(fd) == 0) {
    errno = ENODEV;
    return MAP_FAILED;
  }
  const auto index = static_cast<std::size_t>(offset / 4096);
  if (index >= memory_.size() || length > memory_[index].size()) {
    errno = EINVAL;
    return MAP_FAILED;
  }
  ++mapped;
  return memory_[index].data();
}

int FakeV4l2::munmap(void* /*address*/, std::size_t /*length*/) {
  --mapped;
  return 0;
}

void FakeV4l2::sleep_until_ns(MonoNs when_ns) {
  sleeps.push_back(when_ns);
  clock_ns = std::max(clock_ns, when_ns);
}

MockSys::MockSys(Sys& fake) {
  ON_CALL(*this, open(_, _)).WillByDefault(Invoke(&fake, &Sys::open));
  ON_CALL(*this, close(_)).WillByDefault(Invoke(&fake, &Sys::close));
  ON_CALL(*this, ioctl(_, _, _)).WillByDefault(Invoke(&fake, &Sys::ioctl));
  ON_CALL(*this, poll(_, _, _)).WillByDefault(Invoke(&fake, &Sys::poll));
  ON_CALL(*this, read(_, _, _)).WillByDefault(Invoke(&fake, &Sys::read));
  ON_CALL(*this, mmap(_, _, _, _, _)).WillByDefault(Invoke(&fake, &Sys::mmap));
  ON_CALL(*this, munmap(_, _)).WillByDefault(Invoke(&fake, &Sys::munmap));
  ON_CALL(*this, now_ns()).WillByDefault(Invoke(&fake, &Sys::now_ns));
  ON_CALL(*this, sleep_until_ns(_)).WillByDefault(Invoke(&fake, &Sys::sleep_until_ns));
}

}  // namespace fabmark::drivers::test
