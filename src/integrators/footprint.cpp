// Ray-differential footprints with pbrt-v4's formulas (see footprint.h).
#include "integrators/footprint.h"

#include <algorithm>
#include <cmath>

namespace tessera {

namespace {

/// a·b − c·d (pbrt-v4's DifferenceOfProducts, with its error-free correction term).
float difference_of_products(float a, float b, float c, float d) {
    const float cd = c * d;
    const float err = std::fma(-c, d, cd);
    const float dop = std::fma(a, b, -cd);
    return dop + err;
}

float clamp_derivative(float v) { return std::isfinite(v) ? std::clamp(v, -1e8f, 1e8f) : 0.0f; }

}  // namespace

bool plane_dp_dxy(const RayDifferentials& rd, const Vec3f& p, const Vec3f& n, Vec3f& dpdx,
                  Vec3f& dpdy) {
    const float nx = dot(n, rd.rx_d), ny = dot(n, rd.ry_d);
    if (nx == 0 || ny == 0) return false;
    const float d = -dot(n, p);
    const float tx = (-dot(n, rd.rx_o) - d) / nx;
    const float ty = (-dot(n, rd.ry_o) - d) / ny;
    dpdx = rd.rx_o + rd.rx_d * tx - p;
    dpdy = rd.ry_o + rd.ry_d * ty - p;
    return true;
}

void set_uv_differentials(SurfacePoint& sp, const Vec3f& dpdx, const Vec3f& dpdy) {
    const float ata00 = dot(sp.dpdu, sp.dpdu), ata01 = dot(sp.dpdu, sp.dpdv);
    const float ata11 = dot(sp.dpdv, sp.dpdv);
    float inv_det = 1 / difference_of_products(ata00, ata11, ata01, ata01);
    inv_det = std::isfinite(inv_det) ? inv_det : 0.0f;
    const float atb0x = dot(sp.dpdu, dpdx), atb1x = dot(sp.dpdv, dpdx);
    const float atb0y = dot(sp.dpdu, dpdy), atb1y = dot(sp.dpdv, dpdy);
    sp.dudx = clamp_derivative(difference_of_products(ata11, atb0x, ata01, atb1x) * inv_det);
    sp.dvdx = clamp_derivative(difference_of_products(ata00, atb1x, ata01, atb0x) * inv_det);
    sp.dudy = clamp_derivative(difference_of_products(ata11, atb0y, ata01, atb1y) * inv_det);
    sp.dvdy = clamp_derivative(difference_of_products(ata00, atb1y, ata01, atb0y) * inv_det);
}

bool specular_differentials(const RayDifferentials& in, const SurfacePoint& sp, const Vec3f& wo,
                            const Vec3f& wi, bool transmission, float eta, const Vec3f& dpdx,
                            const Vec3f& dpdy, RayDifferentials& out) {
    Vec3f n = sp.ns;
    Vec3f dndx = sp.dndu * sp.dudx + sp.dndv * sp.dvdx;
    Vec3f dndy = sp.dndu * sp.dudy + sp.dndv * sp.dvdy;
    const Vec3f dwodx = -in.rx_d - wo, dwody = -in.ry_d - wo;
    out.rx_o = sp.p + dpdx;
    out.ry_o = sp.p + dpdy;
    if (!transmission) {
        const float dwon_dx = dot(dwodx, n) + dot(wo, dndx);
        const float dwon_dy = dot(dwody, n) + dot(wo, dndy);
        out.rx_d = wi - dwodx + (dndx * dot(wo, n) + n * dwon_dx) * 2.0f;
        out.ry_d = wi - dwody + (dndy * dot(wo, n) + n * dwon_dy) * 2.0f;
    } else {
        if (dot(wo, n) < 0) {
            n = -n;
            dndx = -dndx;
            dndy = -dndy;
        }
        const float dwon_dx = dot(dwodx, n) + dot(wo, dndx);
        const float dwon_dy = dot(dwody, n) + dot(wo, dndy);
        const float mu = dot(wo, n) / eta - std::abs(dot(wi, n));
        const float k = 1 / eta + 1 / sqr(eta) * dot(wo, n) / dot(wi, n);
        const float dmudx = dwon_dx * k, dmudy = dwon_dy * k;
        out.rx_d = wi - dwodx * eta + (dndx * mu + n * dmudx);
        out.ry_d = wi - dwody * eta + (dndy * mu + n * dmudy);
    }
    // pbrt-v4 squashes differentials that have grown too large.
    return !(length_squared(out.rx_d) > 1e16f || length_squared(out.ry_d) > 1e16f ||
             length_squared(out.rx_o) > 1e16f || length_squared(out.ry_o) > 1e16f);
}

void PathFootprint::compute(SurfacePoint& sp) {
    if (!has_rd_ || !plane_dp_dxy(rd_, sp.p, sp.ng, dpdx_, dpdy_))
        camera_.approximate_dp_dxy(sp.p, sp.ng, dpdx_, dpdy_);
    set_uv_differentials(sp, dpdx_, dpdy_);
}

void PathFootprint::bounce(const SurfacePoint& sp, const Vec3f& wo, const BsdfSample& bs) {
    // pbrt-v4 keeps differentials only for a sample whose flags are exactly
    // SpecularReflection or SpecularTransmission.
    if (!bs.specular || !has_rd_) {
        has_rd_ = false;
        return;
    }
    RayDifferentials next;
    has_rd_ = specular_differentials(rd_, sp, wo, bs.wi, bs.transmission, bs.eta, dpdx_, dpdy_,
                                     next);
    rd_ = next;
}

}  // namespace tessera
