#include "device/rt_setup.hpp"

#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>

namespace activeseat {

namespace {
void* Nothing(void*) { return nullptr; }
}  // namespace

RtCapabilities PrepareRealtime(int priority) {
  RtCapabilities c;
  if (::mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
    c.memory_locked = true;
    c.message = "memory locked";
  } else {
    c.message = std::string("mlockall failed: ") + std::strerror(errno);
  }
  if (priority <= 0) {
    c.message += "; SCHED_FIFO not requested (rt.priority = 0)";
    return c;
  }
  pthread_attr_t attr;
  pthread_attr_init(&attr);
  pthread_attr_setinheritsched(&attr, PTHREAD_EXPLICIT_SCHED);
  pthread_attr_setschedpolicy(&attr, SCHED_FIFO);
  sched_param sp{};
  sp.sched_priority = priority;
  pthread_attr_setschedparam(&attr, &sp);
  pthread_t t;
  const int rc = pthread_create(&t, &attr, Nothing, nullptr);
  pthread_attr_destroy(&attr);
  if (rc == 0) {
    pthread_join(t, nullptr);
    c.fifo_permitted = true;
    c.message += "; SCHED_FIFO " + std::to_string(priority) + " permitted";
  } else {
    c.message +=
        "; SCHED_FIFO " + std::to_string(priority) + " not permitted (" + std::strerror(rc) + ")";
  }
  return c;
}

void PrefaultStack(std::size_t bytes) {
  volatile unsigned char* p = static_cast<volatile unsigned char*>(__builtin_alloca(bytes));
  for (std::size_t i = 0; i < bytes; i += 4096) p[i] = 0;
}

RtThread::~RtThread() { Join(); }

void* RtThread::Trampoline(void* self) {
  static_cast<RtThread*>(self)->fn_();
  return nullptr;
}

bool RtThread::Start(std::function<void()> fn, int priority, int cpu, std::string* message) {
  if (started_) {
    *message = "already started";
    return false;
  }
  fn_ = std::move(fn);
  pthread_attr_t attr;
  pthread_attr_init(&attr);
  pthread_attr_setinheritsched(&attr, PTHREAD_EXPLICIT_SCHED);
  sched_param sp{};
  if (priority > 0) {
    pthread_attr_setschedpolicy(&attr, SCHED_FIFO);
    sp.sched_priority = priority;
  } else {
    pthread_attr_setschedpolicy(&attr, SCHED_OTHER);
  }
  pthread_attr_setschedparam(&attr, &sp);
  if (cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(cpu, &set);
    pthread_attr_setaffinity_np(&attr, sizeof set, &set);
  }
  const int rc = pthread_create(&thread_, &attr, Trampoline, this);
  pthread_attr_destroy(&attr);
  if (rc != 0) {
    *message = std::string("pthread_create: ") + std::strerror(rc);
    return false;
  }
  started_ = true;
  *message = priority > 0 ? "RT thread SCHED_FIFO " + std::to_string(priority)
                          : std::string("RT thread SCHED_OTHER");
  if (cpu >= 0) *message += " on CPU " + std::to_string(cpu);
  return true;
}

void RtThread::Join() {
  if (started_) {
    pthread_join(thread_, nullptr);
    started_ = false;
  }
}

}  // namespace activeseat
