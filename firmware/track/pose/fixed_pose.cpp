// Fixed-point square-marker pose. This translation unit must stay free of
// floating point: tests compile it for aarch64 with -mgeneral-regs-only.

#include "pose/fixed_pose.h"

#include <algorithm>

namespace marq::track::fixed {
namespace {

__extension__ typedef __int128 Wide;  // products of two Q30 values, exact

constexpr std::int64_t kOneQ30 = std::int64_t{1} << 30;
constexpr int kMaxIterations = 20;

std::int64_t abs64(std::int64_t v) { return v < 0 ? -v : v; }

std::uint64_t isqrtWide(Wide value) {
    if (value <= 0) return 0;
    // Shift into 64 bits (an even shift keeps the root exact up to rounding).
    int shift = 0;
    while ((value >> (2 * shift)) > static_cast<Wide>(UINT64_MAX >> 1)) ++shift;
    return isqrt(static_cast<std::uint64_t>(value >> (2 * shift))) << shift;
}

std::int64_t mulQ30(std::int64_t a, std::int64_t b) {
    return static_cast<std::int64_t>((static_cast<Wide>(a) * b) >> 30);
}

std::int64_t divQ30(std::int64_t num, std::int64_t den) {
    return static_cast<std::int64_t>((static_cast<Wide>(num) << 30) / den);
}

/// Makes the columns of R orthonormal (Gram-Schmidt, third = first x second).
bool orthonormalize(std::int64_t R[3][3]) {
    std::int64_t c0[3] = {R[0][0], R[1][0], R[2][0]};
    std::int64_t c1[3] = {R[0][1], R[1][1], R[2][1]};
    auto normalize = [](std::int64_t c[3]) {
        const Wide n2 = static_cast<Wide>(c[0]) * c[0] + static_cast<Wide>(c[1]) * c[1] +
                        static_cast<Wide>(c[2]) * c[2];
        const auto n = static_cast<std::int64_t>(isqrtWide(n2));  // Q30
        if (n == 0) return false;
        for (int i = 0; i < 3; ++i) c[i] = divQ30(c[i], n);
        return true;
    };
    if (!normalize(c0)) return false;
    const std::int64_t dot = mulQ30(c0[0], c1[0]) + mulQ30(c0[1], c1[1]) + mulQ30(c0[2], c1[2]);
    for (int i = 0; i < 3; ++i) c1[i] -= mulQ30(dot, c0[i]);
    if (!normalize(c1)) return false;
    const std::int64_t c2[3] = {mulQ30(c0[1], c1[2]) - mulQ30(c0[2], c1[1]),
                                mulQ30(c0[2], c1[0]) - mulQ30(c0[0], c1[2]),
                                mulQ30(c0[0], c1[1]) - mulQ30(c0[1], c1[0])};
    for (int i = 0; i < 3; ++i) {
        R[i][0] = c0[i];
        R[i][1] = c1[i];
        R[i][2] = c2[i];
    }
    return true;
}

// The square's corners in half-edge units, marq's order.
constexpr std::int64_t kSquareModelQ30[4][3] = {
    {-kOneQ30, -kOneQ30, 0}, {kOneQ30, -kOneQ30, 0}, {kOneQ30, kOneQ30, 0}, {-kOneQ30, kOneQ30, 0}};

/// Model points (Q30, in the caller's unit) and their ideal pixels (Q16).
struct Problem {
    const std::int64_t (*modelQ30)[3] = nullptr;
    const std::int64_t (*pixelQ16)[2] = nullptr;
    int count = 0;
    IntrinsicsQ16 camera;
};

/// One model point's rotated position and camera-frame position (Q30), and
/// its reprojection residual (Q16 px); false if it is behind the camera.
bool project(const Problem& problem, const PoseQ30& pose, int i, std::int64_t rotated[3],
             std::int64_t point[3], std::int64_t residual[2]) {
    const std::int64_t* m = problem.modelQ30[i];
    for (int k = 0; k < 3; ++k) {
        rotated[k] =
            mulQ30(m[0], pose.R[k][0]) + mulQ30(m[1], pose.R[k][1]) + mulQ30(m[2], pose.R[k][2]);
        point[k] = rotated[k] + pose.t[k];
    }
    if (point[2] < kOneQ30 / 1024) return false;
    const std::int64_t xz = divQ30(point[0], point[2]);
    const std::int64_t yz = divQ30(point[1], point[2]);
    residual[0] = mulQ30(problem.camera.fx, xz) + problem.camera.cx - problem.pixelQ16[i][0];
    residual[1] = mulQ30(problem.camera.fy, yz) + problem.camera.cy - problem.pixelQ16[i][1];
    return true;
}

/// Squared reprojection error (Q32 px^2); false if a point is behind the camera.
bool squaredError(const Problem& problem, const PoseQ30& pose, Wide& cost) {
    cost = 0;
    for (int i = 0; i < problem.count; ++i) {
        std::int64_t rotated[3], point[3], r[2];
        if (!project(problem, pose, i, rotated, point, r)) return false;
        cost += static_cast<Wide>(r[0]) * r[0] + static_cast<Wide>(r[1]) * r[1];
    }
    return true;
}

/// Solves A y = b for symmetric positive definite A (Q30) by Cholesky.
bool choleskySolve(std::int64_t A[6][6], const std::int64_t b[6], std::int64_t y[6]) {
    std::int64_t L[6][6] = {};
    for (int j = 0; j < 6; ++j) {
        std::int64_t diagonal = A[j][j];
        for (int k = 0; k < j; ++k) diagonal -= mulQ30(L[j][k], L[j][k]);
        if (diagonal <= 0) return false;
        L[j][j] = static_cast<std::int64_t>(isqrt(static_cast<std::uint64_t>(diagonal) << 30));
        if (L[j][j] == 0) return false;
        for (int i = j + 1; i < 6; ++i) {
            std::int64_t sum = A[i][j];
            for (int k = 0; k < j; ++k) sum -= mulQ30(L[i][k], L[j][k]);
            L[i][j] = divQ30(sum, L[j][j]);
        }
    }
    std::int64_t z[6];
    for (int i = 0; i < 6; ++i) {
        std::int64_t sum = b[i];
        for (int k = 0; k < i; ++k) sum -= mulQ30(L[i][k], z[k]);
        z[i] = divQ30(sum, L[i][i]);
    }
    for (int i = 5; i >= 0; --i) {
        std::int64_t sum = z[i];
        for (int k = i + 1; k < 6; ++k) sum -= mulQ30(L[k][i], y[k]);
        y[i] = divQ30(sum, L[i][i]);
    }
    return true;
}

/// R <- exp([w]x) R (second order, re-orthonormalized), t <- t + dt.
bool applyStep(const PoseQ30& pose, const std::int64_t d[6], int halvings, PoseQ30& out) {
    std::int64_t w[3], dt[3];
    for (int k = 0; k < 3; ++k) {
        w[k] = d[k] >> halvings;
        dt[k] = d[k + 3] >> halvings;
    }
    const std::int64_t W[3][3] = {{0, -w[2], w[1]}, {w[2], 0, -w[0]}, {-w[1], w[0], 0}};
    std::int64_t E[3][3];
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            std::int64_t w2 = 0;
            for (int k = 0; k < 3; ++k) w2 += mulQ30(W[i][k], W[k][j]);
            E[i][j] = (i == j ? kOneQ30 : 0) + W[i][j] + w2 / 2;
        }
    }
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            std::int64_t sum = 0;
            for (int k = 0; k < 3; ++k) sum += mulQ30(E[i][k], pose.R[k][j]);
            out.R[i][j] = sum;
        }
        out.t[i] = pose.t[i] + dt[i];
    }
    return orthonormalize(out.R);
}

/// Gauss-Newton from `pose`; returns the final squared error (Q32 px^2) or -1.
Wide refine(const Problem& problem, PoseQ30& pose) {
    Wide cost = 0;
    if (!squaredError(problem, pose, cost)) return -1;
    for (int iteration = 0; iteration < kMaxIterations; ++iteration) {
        // Normal equations accumulated point by point (integer sums are exact,
        // so the order does not matter). Jacobian rows in Q16 px per rad / per
        // unit, for the left-multiplied rotation increment and the translation.
        Wide A[6][6] = {}, g[6] = {};
        for (int i = 0; i < problem.count; ++i) {
            std::int64_t q[3], p[3], r[2];
            if (!project(problem, pose, i, q, p, r)) return -1;
            const std::int64_t fxz = divQ30(problem.camera.fx, p[2]);  // Q16 px per unit
            const std::int64_t fyz = divQ30(problem.camera.fy, p[2]);
            const std::int64_t xz = divQ30(p[0], p[2]), yz = divQ30(p[1], p[2]);  // Q30
            const std::int64_t du[3] = {fxz, 0, -mulQ30(fxz, xz)};
            const std::int64_t dv[3] = {0, fyz, -mulQ30(fyz, yz)};
            // dP/dw = -[q]x
            const std::int64_t dPdw[3][3] = {{0, q[2], -q[1]}, {-q[2], 0, q[0]}, {q[1], -q[0], 0}};
            std::int64_t J[2][6];
            for (int k = 0; k < 3; ++k) {
                J[0][k] = mulQ30(du[0], dPdw[0][k]) + mulQ30(du[1], dPdw[1][k]) +
                          mulQ30(du[2], dPdw[2][k]);
                J[1][k] = mulQ30(dv[0], dPdw[0][k]) + mulQ30(dv[1], dPdw[1][k]) +
                          mulQ30(dv[2], dPdw[2][k]);
                J[0][k + 3] = du[k];
                J[1][k + 3] = dv[k];
            }
            for (int row = 0; row < 2; ++row) {
                for (int k = 0; k < 6; ++k) {
                    g[k] += static_cast<Wide>(J[row][k]) * r[row];
                    for (int l = k; l < 6; ++l) A[k][l] += static_cast<Wide>(J[row][k]) * J[row][l];
                }
            }
        }
        // Jacobi scaling: unit diagonal, so Q30 holds the whole matrix.
        std::int64_t s[6];
        for (int k = 0; k < 6; ++k) {
            s[k] = static_cast<std::int64_t>(isqrtWide(A[k][k]));  // Q16
            if (s[k] == 0) return cost;
        }
        std::int64_t As[6][6], bs[6], y[6];
        for (int k = 0; k < 6; ++k) {
            for (int l = k; l < 6; ++l) {
                As[k][l] = As[l][k] =
                    static_cast<std::int64_t>((A[k][l] << 30) / (static_cast<Wide>(s[k]) * s[l]));
            }
            As[k][k] += kOneQ30 >> 20;  // keeps a rank-deficient view solvable
            bs[k] = static_cast<std::int64_t>(-(g[k] << 14) / s[k]);  // Q30 px
        }
        if (!choleskySolve(As, bs, y)) return cost;
        std::int64_t d[6];
        std::int64_t largest = 0;
        for (int k = 0; k < 6; ++k) {
            d[k] = static_cast<std::int64_t>((static_cast<Wide>(y[k]) << 16) / s[k]);  // Q30
            largest = std::max(largest, abs64(d[k]));
        }
        bool improved = false;
        for (int halvings = 0; halvings < 5 && !improved; ++halvings) {
            PoseQ30 candidate;
            Wide costC = 0;
            if (applyStep(pose, d, halvings, candidate) &&
                squaredError(problem, candidate, costC) && costC <= cost) {
                pose = candidate;
                cost = costC;
                improved = true;
            }
        }
        // Converged: the step is below 1e-7 rad / units.
        if (!improved || largest < 108) break;
    }
    return cost;
}

std::int64_t rmsQ16(Wide cost, int count) {
    return static_cast<std::int64_t>(isqrtWide(cost / count));
}

/// Pose from the homography of the unit square to the normalized corners.
bool initialPose(const Problem& problem, PoseQ30& pose) {
    Wide x[4], y[4];
    for (int i = 0; i < 4; ++i) {
        x[i] = divQ30(problem.pixelQ16[i][0] - problem.camera.cx, problem.camera.fx);
        y[i] = divQ30(problem.pixelQ16[i][1] - problem.camera.cy, problem.camera.fy);
    }
    // Heckbert's square-to-quad: (0,0) (1,0) (1,1) (0,1) -> corners 0..3.
    const Wide sx = x[0] - x[1] + x[2] - x[3], sy = y[0] - y[1] + y[2] - y[3];
    const Wide dx1 = x[1] - x[2], dx2 = x[3] - x[2], dy1 = y[1] - y[2], dy2 = y[3] - y[2];
    const Wide w = (dx1 * dy2 - dx2 * dy1) >> 30;
    if (w == 0) return false;
    const Wide g = (sx * dy2 - dx2 * sy) >> 30;
    const Wide h = (dx1 * sy - sx * dy1) >> 30;
    const Wide a = (x[1] - x[0]) * w + g * x[1], b = (x[3] - x[0]) * w + h * x[3], c = x[0] * w;
    const Wide d = (y[1] - y[0]) * w + g * y[1], e = (y[3] - y[0]) * w + h * y[3], f = y[0] * w;
    // Marker plane (X, Y) = (2s - 1, 2t - 1): columns for X, Y and 1 (x2).
    // Rows 0 and 1 are in Q60, row 2 in Q30: bring row 2 to Q60.
    Wide H[3][3] = {
        {a, b, a + b + 2 * c}, {d, e, d + e + 2 * f}, {g << 30, h << 30, (g + h + 2 * w) << 30}};
    Wide largest = 0;
    for (auto& row : H) {
        for (Wide v : row) largest = std::max(largest, v < 0 ? -v : v);
    }
    int shift = 0;
    while ((largest >> shift) >= (Wide{1} << 29)) ++shift;
    std::int64_t M[3][3];
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) M[i][j] = static_cast<std::int64_t>(H[i][j] >> shift);
    }
    auto norm = [&](int col) {
        return static_cast<std::int64_t>(isqrtWide(static_cast<Wide>(M[0][col]) * M[0][col] +
                                                   static_cast<Wide>(M[1][col]) * M[1][col] +
                                                   static_cast<Wide>(M[2][col]) * M[2][col]));
    };
    const std::int64_t n0 = norm(0), n1 = norm(1);
    if (n0 == 0 || n1 == 0) return false;
    // The marker is in front of the camera.
    const std::int64_t sign = M[2][2] < 0 ? -1 : 1;
    for (int i = 0; i < 3; ++i) {
        pose.R[i][0] = sign * divQ30(M[i][0], n0);
        pose.R[i][1] = sign * divQ30(M[i][1], n1);
        pose.t[i] =
            sign * static_cast<std::int64_t>((static_cast<Wide>(M[i][2]) << 31) / (n0 + n1));
    }
    return orthonormalize(pose.R);
}

/// The planar ambiguity's other pose: the marker normal mirrored about the
/// line of sight to its centre, in-plane orientation kept.
bool mirroredTilt(const PoseQ30& pose, PoseQ30& out) {
    const Wide t2 = static_cast<Wide>(pose.t[0]) * pose.t[0] +
                    static_cast<Wide>(pose.t[1]) * pose.t[1] +
                    static_cast<Wide>(pose.t[2]) * pose.t[2];
    const auto tn = static_cast<std::int64_t>(isqrtWide(t2));
    if (tn == 0) return false;
    const std::int64_t sight[3] = {divQ30(pose.t[0], tn), divQ30(pose.t[1], tn),
                                   divQ30(pose.t[2], tn)};
    // Half turns about the line of sight, then about the new normal.
    auto halfTurn = [](const std::int64_t axis[3], const std::int64_t in[3][3],
                       std::int64_t result[3][3]) {
        for (int i = 0; i < 3; ++i) {
            for (int j = 0; j < 3; ++j) {
                std::int64_t sum = 0;
                for (int k = 0; k < 3; ++k) {
                    const std::int64_t m = 2 * mulQ30(axis[i], axis[k]) - (i == k ? kOneQ30 : 0);
                    sum += mulQ30(m, in[k][j]);
                }
                result[i][j] = sum;
            }
        }
    };
    std::int64_t once[3][3];
    halfTurn(sight, pose.R, once);
    const std::int64_t normal[3] = {once[0][2], once[1][2], once[2][2]};
    halfTurn(normal, once, out.R);
    for (int i = 0; i < 3; ++i) out.t[i] = pose.t[i];
    return orthonormalize(out.R);
}

}  // namespace

SquarePoseQ estimateSquarePoseQ(const std::array<PointQ8, 4>& corners,
                                const IntrinsicsQ16& camera) {
    SquarePoseQ result;
    if (camera.fx <= 0 || camera.fy <= 0) return result;
    std::int64_t pixelQ16[4][2];
    for (int i = 0; i < 4; ++i) {
        pixelQ16[i][0] = static_cast<std::int64_t>(corners[i].x) << 8;
        pixelQ16[i][1] = static_cast<std::int64_t>(corners[i].y) << 8;
    }
    const Problem problem{kSquareModelQ30, pixelQ16, 4, camera};
    PoseQ30 first;
    if (!initialPose(problem, first)) return result;
    PoseQ30 second;
    const bool haveSecond = mirroredTilt(first, second);
    const Wide firstCost = refine(problem, first);
    const Wide secondCost = haveSecond ? refine(problem, second) : Wide{-1};
    if (firstCost < 0 && secondCost < 0) return result;
    const bool secondWins = secondCost >= 0 && (firstCost < 0 || secondCost < firstCost);
    result.valid = true;
    result.pose = secondWins ? second : first;
    result.rmsErrorQ16 = rmsQ16(secondWins ? secondCost : firstCost, 4);
    const Wide otherCost = secondWins ? firstCost : secondCost;
    if (otherCost >= 0) {
        result.alternativeValid = true;
        result.alternative = secondWins ? first : second;
        result.alternativeRmsErrorQ16 = rmsQ16(otherCost, 4);
    }
    return result;
}

PointPoseQ refinePointPoseQ(const std::int64_t (*modelQ30)[3], const std::int64_t (*pixelQ16)[2],
                            int count, const IntrinsicsQ16& camera, const PoseQ30& initial) {
    PointPoseQ result;
    if (count < 4 || camera.fx <= 0 || camera.fy <= 0) return result;
    const Problem problem{modelQ30, pixelQ16, count, camera};
    result.pose = initial;
    const Wide cost = refine(problem, result.pose);
    if (cost < 0) return result;
    result.valid = true;
    result.rmsErrorQ16 = rmsQ16(cost, count);
    return result;
}

}  // namespace marq::track::fixed
