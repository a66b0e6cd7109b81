#pragma once
// A thin layer over the two Embree APIs in the wild: Debian 12 ships Embree 3.13, Debian 13
// Embree 4. The calls we use differ only in the include path and in how the per-query
// context is passed (Embree 3: RTCIntersectContext argument before the ray; Embree 4: an
// optional RTCIntersectArguments/RTCOccludedArguments after it).
#if PRETOUCH_EMBREE_MAJOR >= 4
#include <embree4/rtcore.h>
#else
#include <embree3/rtcore.h>
#endif

namespace pretouch::world::embree {

inline void intersect1(RTCScene scene, RTCRayHit& rayhit, bool coherent) {
#if RTC_VERSION_MAJOR >= 4
  RTCIntersectArguments args;
  rtcInitIntersectArguments(&args);
  args.flags = coherent ? RTC_RAY_QUERY_FLAG_COHERENT : RTC_RAY_QUERY_FLAG_INCOHERENT;
  rtcIntersect1(scene, &rayhit, &args);
#else
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = coherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
  rtcIntersect1(scene, &context, &rayhit);
#endif
}

inline void occluded1(RTCScene scene, RTCRay& ray) {
#if RTC_VERSION_MAJOR >= 4
  rtcOccluded1(scene, &ray, nullptr);
#else
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  rtcOccluded1(scene, &context, &ray);
#endif
}

// Packets of 8 rays: Embree traces them together with SIMD when the CPU has AVX and falls
// back to single rays otherwise, so the call is always valid.
inline void intersect8(const int* valid, RTCScene scene, RTCRayHit8& rayhit, bool coherent) {
#if RTC_VERSION_MAJOR >= 4
  RTCIntersectArguments args;
  rtcInitIntersectArguments(&args);
  args.flags = coherent ? RTC_RAY_QUERY_FLAG_COHERENT : RTC_RAY_QUERY_FLAG_INCOHERENT;
  rtcIntersect8(valid, scene, &rayhit, &args);
#else
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = coherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
  rtcIntersect8(valid, scene, &context, &rayhit);
#endif
}

inline void occluded8(const int* valid, RTCScene scene, RTCRay8& ray) {
#if RTC_VERSION_MAJOR >= 4
  rtcOccluded8(valid, scene, &ray, nullptr);
#else
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  rtcOccluded8(valid, scene, &context, &ray);
#endif
}

}  // namespace pretouch::world::embree
