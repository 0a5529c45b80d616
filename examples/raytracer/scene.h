/* The scene image that xrti/render/ writes and the ray tracer reads: little-endian, every field
 * 4 bytes. The header, then bvh2_count two-box nodes (bvh2_node), node_count BVH nodes (bvh_node),
 * then triangle_count triangles, their vertex normals and their albedos, each array in the BVH's
 * leaf order. Both node arrays hold the same tree. xrti/render/scene.py holds the same layout
 * (SCENE_HEADER, BVH2_NODE, BVH_NODE); tests/test_raytracer.py renders through both. */
#ifndef SCENE_H
#define SCENE_H

#include <stdint.h>

#include "rti2.h"

#define SCENE_MAGIC 0x53545258u /* "XRTS" */
#define SCENE_VERSION 2u

typedef struct {
    uint32_t magic, version;
    uint32_t width, height;
    uint32_t node_count, triangle_count, bvh2_count;
    rti_vec3 root_lo, root_hi; /* the root's box: a bvh2_node holds only its children's */
    rti_vec3 eye;
    rti_vec3 corner, du, dv; /* the ray through pixel (x, y) aims at corner + (x + 1/2) du + (y + 1/2) dv */
    rti_vec3 light;          /* a point light above every triangle, see shadowed() */
    rti_vec3 background;
    float ambient;           /* the share of the albedo that needs no light */
    float shadow_bias;       /* shadow rays start this far off the surface, along the normal */
} scene_header;

/* A binary BVH node. count > 0: a leaf with triangles first .. first + count - 1; count == 0:
 * an inner node whose children are nodes first and first + 1. */
typedef struct {
    rti_vec3 lo, hi;
    uint32_t first, count;
} bvh_node;

/* The BVH2 node, an interface fixed between the software traversal and the Xrti 2 node test, so
 * defined once, as the unit reads it (rti2.h): both children's boxes (lo.xyz hi.xyz of child 0, then
 * child 1) in 16 words, 64-byte aligned. count[k] == 0: child k is the inner node ref[k];
 * count[k] > 0: a leaf of count[k] triangles from ref[k]. An empty slot has lo = +inf, hi = -inf
 * and count 0. Node 0 is the root. */
#define BVH2_ALIGN 64
typedef rti2_node bvh2_node;

typedef struct {
    const scene_header *header;
    const bvh_node *nodes;
    const bvh2_node *bvh2; /* 64-byte aligned */
    const rti_triangle *triangles;
    const rti_triangle *normals; /* the vertex normals of each triangle, in the order p0, p1, p2 */
    const rti_vec3 *albedo;
} scene;

/* The output image, top row first: width * height RGB bytes; width * height int32, the triangle each
 * primary ray hit (an index into the scene's arrays) or -1; width * height float32, the t of that hit
 * (3e38 for a miss), so that a bit-exact comparison sees more than 8-bit colours. A run given a row
 * range writes the same for its rows only, with height = the range's row count. */

#endif
