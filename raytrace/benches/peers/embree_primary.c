/* The peer of the SIMD phase: Embree 3's nearest hit of every primary ray of an image over a
 * set of spheres (Embree's own sphere primitive), as 16-ray packets of 4 x 4 pixels and as
 * single rays, rows of blocks shared over OpenMP threads. Built and run by
 * raytrace/benches/peers.rs, which writes the input and reads the one line this prints.
 *
 * Input (text): "W H REPS THREADS", then the eye, forward, right and up vectors (3 floats each,
 * as raytrace's Compiled<f32> holds them), then "N" and N lines "x y z r".
 * Output: "build_ms P packet16_ms P single_ms P hits H" (medians over REPS after a warm-up; H
 * the pixels whose ray hits a sphere, the same count raytrace's search must find). The times
 * include making each ray (as raytrace's SIMD phase's include its directions). */
#include <embree3/rtcore.h>
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>

static float eye[3], fwd[3], rgt[3], up[3];
static int W, H;

/* raytrace's Compiled::primary_dir: forward + right u + up v, normalised. */
static void primary_dir(int px, int py, float d[3]) {
    float u = (float)((2.0 * (px + 0.5)) * (1.0 / W) - 1.0);
    float v = (float)(1.0 - (2.0 * (py + 0.5)) * (1.0 / H));
    float x = fwd[0] + rgt[0] * u + up[0] * v;
    float y = fwd[1] + rgt[1] * u + up[1] * v;
    float z = fwd[2] + rgt[2] * u + up[2] * v;
    float l = sqrtf(x * x + y * y + z * z);
    d[0] = x / l;
    d[1] = y / l;
    d[2] = z / l;
}

static double now_ms(void) { return omp_get_wtime() * 1e3; }

static int cmp(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *v, int n) {
    qsort(v, n, sizeof(double), cmp);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

static long packets(RTCScene scene) {
    long hits = 0;
#pragma omp parallel for schedule(dynamic, 1) reduction(+ : hits)
    for (int by = 0; by < (H + 3) / 4; by++) {
        struct RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
        for (int bx = 0; bx < (W + 3) / 4; bx++) {
            struct RTCRayHit16 rh;
            int valid[16];
            for (int i = 0; i < 16; i++) {
                int px = bx * 4 + i % 4, py = by * 4 + i / 4;
                float d[3] = {0, 0, 1};
                valid[i] = (px < W && py < H) ? -1 : 0;
                if (valid[i]) primary_dir(px, py, d);
                rh.ray.org_x[i] = eye[0];
                rh.ray.org_y[i] = eye[1];
                rh.ray.org_z[i] = eye[2];
                rh.ray.dir_x[i] = d[0];
                rh.ray.dir_y[i] = d[1];
                rh.ray.dir_z[i] = d[2];
                rh.ray.tnear[i] = 0.0f;
                rh.ray.tfar[i] = INFINITY;
                rh.ray.time[i] = 0.0f;
                rh.ray.mask[i] = 0xffffffffu;
                rh.ray.flags[i] = 0;
                rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
            }
            rtcIntersect16(valid, scene, &ctx, &rh);
            for (int i = 0; i < 16; i++) hits += valid[i] && rh.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID;
        }
    }
    return hits;
}

static long singles(RTCScene scene) {
    long hits = 0;
#pragma omp parallel for schedule(dynamic, 1) reduction(+ : hits)
    for (int py = 0; py < H; py++) {
        struct RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        for (int px = 0; px < W; px++) {
            struct RTCRayHit rh;
            float d[3];
            primary_dir(px, py, d);
            rh.ray.org_x = eye[0];
            rh.ray.org_y = eye[1];
            rh.ray.org_z = eye[2];
            rh.ray.dir_x = d[0];
            rh.ray.dir_y = d[1];
            rh.ray.dir_z = d[2];
            rh.ray.tnear = 0.0f;
            rh.ray.tfar = INFINITY;
            rh.ray.time = 0.0f;
            rh.ray.mask = 0xffffffffu;
            rh.ray.flags = 0;
            rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
            rtcIntersect1(scene, &ctx, &rh);
            hits += rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
        }
    }
    return hits;
}

int main(int argc, char **argv) {
    FILE *f = argc > 1 ? fopen(argv[1], "r") : stdin;
    int reps, threads;
    long n;
    if (!f || fscanf(f, "%d %d %d %d", &W, &H, &reps, &threads) != 4 || reps < 1) {
        fprintf(stderr, "embree_primary: expected W H REPS THREADS\n");
        return 2;
    }
    float *vecs[4] = {eye, fwd, rgt, up};
    for (int k = 0; k < 4; k++)
        if (fscanf(f, "%f %f %f", &vecs[k][0], &vecs[k][1], &vecs[k][2]) != 3) {
            fprintf(stderr, "embree_primary: expected the camera's four vectors\n");
            return 2;
        }
    if (fscanf(f, "%ld", &n) != 1 || n < 1) {
        fprintf(stderr, "embree_primary: expected a sphere count\n");
        return 2;
    }
    omp_set_num_threads(threads);
    /* Embree's own (TBB) threads only build; left at THREADS they spin beside the OpenMP threads
     * that trace and slow them (measured: packets 6.6 ms against 4.8 at 10 spheres), so the
     * device builds on one thread and the build is timed apart. */
    RTCDevice dev = rtcNewDevice("threads=1");
    if (!dev) {
        fprintf(stderr, "embree_primary: no Embree device\n");
        return 1;
    }
    float *spheres = malloc(sizeof(float) * 4 * n);
    for (long i = 0; i < 4 * n; i++)
        if (fscanf(f, "%f", &spheres[i]) != 1) {
            fprintf(stderr, "embree_primary: sphere %ld is incomplete\n", i / 4);
            return 2;
        }
    double *t = malloc(sizeof(double) * reps);
    RTCScene scene = NULL;
    for (int r = 0; r <= reps; r++) {
        if (scene) rtcReleaseScene(scene);
        double t0 = now_ms();
        scene = rtcNewScene(dev);
        RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_SPHERE_POINT);
        float *v = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, 4 * sizeof(float), n);
        for (long i = 0; i < 4 * n; i++) v[i] = spheres[i];
        rtcCommitGeometry(g);
        rtcAttachGeometry(scene, g);
        rtcReleaseGeometry(g);
        rtcCommitScene(scene);
        if (r > 0) t[r - 1] = now_ms() - t0;
    }
    double build = median(t, reps);
    long hits = 0, hits1 = 0;
    for (int r = 0; r <= reps; r++) {
        double t0 = now_ms();
        hits = packets(scene);
        if (r > 0) t[r - 1] = now_ms() - t0;
    }
    double packet = median(t, reps);
    for (int r = 0; r <= reps; r++) {
        double t0 = now_ms();
        hits1 = singles(scene);
        if (r > 0) t[r - 1] = now_ms() - t0;
    }
    double single = median(t, reps);
    if (hits != hits1) {
        fprintf(stderr, "embree_primary: packets hit %ld pixels, single rays %ld\n", hits, hits1);
        return 1;
    }
    printf("build_ms %.4f packet16_ms %.4f single_ms %.4f hits %ld\n", build, packet, single, hits);
    rtcReleaseScene(scene);
    rtcReleaseDevice(dev);
    return 0;
}
