/* blender_script.c: the Blender script `veggie export` writes beside the instance PLY (export.h).
 * The Python below is the whole script; @NAME@ fields are filled from vw_blender_options. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"
#include "export/export.h"

static const char script_template[] =
    "# build_scene.py: written by `veggie export` beside instances.ply. Builds the Veggie World in\n"
    "# Blender (3.4, Debian's) with Geometry Nodes and renders it with Cycles.\n"
    "#   blender -b --factory-startup --python build_scene.py -- [--out render.png] [--samples N]\n"
    "#           [--width W] [--height H] [--save scene.blend] [--no-render]\n"
    "#   python3 build_scene.py --check     (no Blender: reads the files and checks the rotations)\n"
    "# Blender 3.4 imports neither glTF instancing nor PLY attributes, so this script reads the\n"
    "# instance PLY itself with numpy. Instance on Points takes Euler rotations (XYZ), and Collection\n"
    "# Info orders the prototypes by name, hence their index prefixes. A colour mode other than own\n"
    "# (veggie export --color) gives each instance tint_r tint_g tint_b: the linear gain on its\n"
    "# prototype's vertex colours, an instance attribute the material multiplies by.\n"
    "import math\n"
    "import os\n"
    "import sys\n"
    "\n"
    "import numpy as np\n"
    "\n"
    "HERE = os.path.dirname(os.path.abspath(__file__))\n"
    "INSTANCES = os.path.join(HERE, '@INSTANCES@')\n"
    "PROTOTYPES = os.path.join(HERE, '@PROTOTYPES@')\n"
    "UP = (@UP@)\n"
    "BOUNDS_LO = (@LO@)\n"
    "BOUNDS_HI = (@HI@)\n"
    "SAMPLES = @SAMPLES@\n"
    "WIDTH = @WIDTH@\n"
    "HEIGHT = @HEIGHT@\n"
    "SUN_ELEVATION, SUN_AZIMUTH = 50.0, 35.0  # as `veggie render` lights it\n"
    "LIGHT = '@LIGHT@'  # sun, or capture: the colours carry the photos' light (emission, no lights)\n"
    "FOV_DEG = 40.0\n"
    "\n"
    "PLY_TYPES = {'char': 'i1', 'uchar': 'u1', 'short': '<i2', 'ushort': '<u2', 'int': '<i4', 'uint': '<u4',\n"
    "             'float': '<f4', 'double': '<f8', 'int8': 'i1', 'uint8': 'u1', 'int16': '<i2', 'uint16': '<u2',\n"
    "             'int32': '<i4', 'uint32': '<u4', 'float32': '<f4', 'float64': '<f8'}\n"
    "\n"
    "\n"
    "def read_ply(path):\n"
    "    # Binary little-endian PLY with fixed-size records (faces: triangles) -> {element: array}.\n"
    "    with open(path, 'rb') as f:\n"
    "        data = f.read()\n"
    "    end = data.index(b'end_header\\n') + len(b'end_header\\n')\n"
    "    header = data[:end].decode('ascii').splitlines()\n"
    "    if header[0] != 'ply' or header[1].split()[1] != 'binary_little_endian':\n"
    "        raise ValueError(path + ': not a binary little-endian PLY')\n"
    "    elements = []\n"
    "    for line in header:\n"
    "        w = line.split()\n"
    "        if w and w[0] == 'element':\n"
    "            elements.append((w[1], int(w[2]), []))\n"
    "        elif w and w[0] == 'property':\n"
    "            if w[1] == 'list':\n"
    "                elements[-1][2].append(('count_' + w[4], PLY_TYPES[w[2]], None))\n"
    "                elements[-1][2].append((w[4], PLY_TYPES[w[3]], (3,)))\n"
    "            else:\n"
    "                elements[-1][2].append((w[2], PLY_TYPES[w[1]], None))\n"
    "    out, off = {}, end\n"
    "    for name, count, props in elements:\n"
    "        dt = np.dtype([(p, t, s) if s else (p, t) for p, t, s in props])\n"
    "        out[name] = np.frombuffer(data, dtype=dt, count=count, offset=off)\n"
    "        off += dt.itemsize * count\n"
    "    return out\n"
    "\n"
    "\n"
    "def quat_to_matrix(q):\n"
    "    w, x, y, z = (q[:, i].astype(np.float64) for i in range(4))\n"
    "    r = np.empty((len(q), 3, 3))\n"
    "    r[:, 0, 0] = 1 - 2 * (y * y + z * z); r[:, 0, 1] = 2 * (x * y - w * z); r[:, 0, 2] = 2 * (x * z + w * y)\n"
    "    r[:, 1, 0] = 2 * (x * y + w * z); r[:, 1, 1] = 1 - 2 * (x * x + z * z); r[:, 1, 2] = 2 * (y * z - w * x)\n"
    "    r[:, 2, 0] = 2 * (x * z - w * y); r[:, 2, 1] = 2 * (y * z + w * x); r[:, 2, 2] = 1 - 2 * (x * x + y * y)\n"
    "    return r\n"
    "\n"
    "\n"
    "def matrix_to_euler_xyz(r):\n"
    "    # Blender's XYZ order: R = Rz(c) Ry(b) Rx(a).\n"
    "    b = np.arcsin(np.clip(-r[:, 2, 0], -1.0, 1.0))\n"
    "    a = np.arctan2(r[:, 2, 1], r[:, 2, 2])\n"
    "    c = np.arctan2(r[:, 1, 0], r[:, 0, 0])\n"
    "    lock = np.abs(r[:, 2, 0]) > 0.999999\n"
    "    a[lock] = 0.0\n"
    "    c[lock] = np.arctan2(-r[lock, 0, 1], r[lock, 1, 1])\n"
    "    return np.stack([a, b, c], axis=1)\n"
    "\n"
    "\n"
    "def euler_xyz_to_matrix(e):\n"
    "    ca, sa = np.cos(e[:, 0]), np.sin(e[:, 0])\n"
    "    cb, sb = np.cos(e[:, 1]), np.sin(e[:, 1])\n"
    "    cc, sc = np.cos(e[:, 2]), np.sin(e[:, 2])\n"
    "    r = np.empty((len(e), 3, 3))\n"
    "    r[:, 0, 0] = cc * cb; r[:, 0, 1] = cc * sb * sa - sc * ca; r[:, 0, 2] = cc * sb * ca + sc * sa\n"
    "    r[:, 1, 0] = sc * cb; r[:, 1, 1] = sc * sb * sa + cc * ca; r[:, 1, 2] = sc * sb * ca - cc * sa\n"
    "    r[:, 2, 0] = -sb; r[:, 2, 1] = cb * sa; r[:, 2, 2] = cb * ca\n"
    "    return r\n"
    "\n"
    "\n"
    "def load():\n"
    "    v = read_ply(INSTANCES)['vertex']\n"
    "    pos = np.stack([v['x'], v['y'], v['z']], axis=1).astype(np.float32)\n"
    "    quat = np.stack([v['qw'], v['qx'], v['qy'], v['qz']], axis=1)\n"
    "    scale = np.stack([v['scale_x'], v['scale_y'], v['scale_z']], axis=1).astype(np.float32)\n"
    "    euler = matrix_to_euler_xyz(quat_to_matrix(quat)).astype(np.float32)\n"
    "    protos = sorted(f for f in os.listdir(PROTOTYPES) if f.endswith('.ply'))\n"
    "    tint = np.stack([v['tint_r'], v['tint_g'], v['tint_b']], axis=1).astype(np.float32) if 'tint_r' in "
    "v.dtype.names else None\n"
    "    return pos, quat, euler, scale, v['veggie'].astype(np.int32), protos, tint\n"
    "\n"
    "\n"
    "def check():\n"
    "    pos, quat, euler, scale, veggie, protos, tint = load()\n"
    "    err = float(np.abs(euler_xyz_to_matrix(euler.astype(np.float64)) - quat_to_matrix(quat)).max()) if len(pos) "
    "else 0.0\n"
    "    for i, name in enumerate(protos):\n"
    "        if int(name.split('_')[0]) != i:\n"
    "            raise SystemExit('prototype %s is not number %d' % (name, i))\n"
    "        read_ply(os.path.join(PROTOTYPES, name))\n"
    "    bad = int(((veggie < 0) | (veggie >= len(protos))).sum())\n"
    "    bad_tint = 0 if tint is None else int((~np.isfinite(tint) | (tint < 0)).sum())\n"
    "    print('instances %d prototypes %d max_rotation_error %.3g bad_ids %d tinted %d bad_tints %d' % (len(pos), "
    "len(protos), err, bad, tint is not None, bad_tint))\n"
    "    if err > 1e-4 or bad or bad_tint:\n"
    "        raise SystemExit(1)\n"
    "\n"
    "\n"
    "def options():\n"
    "    argv = sys.argv[sys.argv.index('--') + 1:] if '--' in sys.argv else []\n"
    "    o = {'out': os.path.join(HERE, 'blender_render.png'), 'samples': SAMPLES, 'width': WIDTH, 'height': HEIGHT,\n"
    "         'save': None, 'render': True}\n"
    "    i = 0\n"
    "    while i < len(argv):\n"
    "        a = argv[i]\n"
    "        if a == '--no-render':\n"
    "            o['render'] = False\n"
    "            i += 1\n"
    "            continue\n"
    "        if a not in ('--out', '--samples', '--width', '--height', '--save') or i + 1 >= len(argv):\n"
    "            raise SystemExit('build_scene.py: unknown option ' + a)\n"
    "        val = argv[i + 1]\n"
    "        o[a[2:]] = int(val) if a in ('--samples', '--width', '--height') else val\n"
    "        i += 2\n"
    "    return o\n"
    "\n"
    "\n"
    "def srgb_to_linear(c):\n"
    "    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)\n"
    "\n"
    "\n"
    "def build(o):\n"
    "    import bpy\n"
    "    from mathutils import Matrix, Vector\n"
    "    t0 = __import__('time').time()\n"
    "    pos, quat, euler, scale, veggie, protos, tint = load()\n"
    "    scene = bpy.context.scene\n"
    "    for obj in list(bpy.data.objects):\n"
    "        bpy.data.objects.remove(obj, do_unlink=True)\n"
    "    mat = bpy.data.materials.new('veggie vertex colour')\n"
    "    mat.use_nodes = True\n"
    "    bsdf = mat.node_tree.nodes['Principled BSDF']\n"
    "    bsdf.inputs['Roughness'].default_value = 0.8\n"
    "    attr = mat.node_tree.nodes.new('ShaderNodeAttribute')\n"
    "    attr.attribute_name = 'Col'\n"
    "    base = attr.outputs['Color']\n"
    "    if tint is not None:  # the instance's gain (Instance on Points carries point attributes to instances)\n"
    "        gain = mat.node_tree.nodes.new('ShaderNodeAttribute')\n"
    "        gain.attribute_type = 'INSTANCER'\n"
    "        gain.attribute_name = 'veggie_tint'\n"
    "        mul = mat.node_tree.nodes.new('ShaderNodeVectorMath')\n"
    "        mul.operation = 'MULTIPLY'\n"
    "        mat.node_tree.links.new(attr.outputs['Vector'], mul.inputs[0])\n"
    "        mat.node_tree.links.new(gain.outputs['Vector'], mul.inputs[1])\n"
    "        base = mul.outputs['Vector']\n"
    "    mat.node_tree.links.new(base, bsdf.inputs['Base Color'])\n"
    "    if LIGHT == 'capture':  # the radiance is the colour: an emission of strength 1 in place of the BSDF\n"
    "        emit = mat.node_tree.nodes.new('ShaderNodeEmission')\n"
    "        mat.node_tree.links.new(base, emit.inputs['Color'])\n"
    "        out = mat.node_tree.nodes['Material Output']\n"
    "        mat.node_tree.links.new(emit.outputs['Emission'], out.inputs['Surface'])\n"
    "    coll = bpy.data.collections.new('veggie_prototypes')\n"
    "    scene.collection.children.link(coll)\n"
    "    for name in protos:\n"
    "        ply = read_ply(os.path.join(PROTOTYPES, name))\n"
    "        v, faces = ply['vertex'], ply['face']['vertex_indices'].astype(np.int32)\n"
    "        me = bpy.data.meshes.new(name[:-4])\n"
    "        me.vertices.add(len(v))\n"
    "        me.vertices.foreach_set('co', np.stack([v['x'], v['y'], v['z']], axis=1).astype(np.float32).ravel())\n"
    "        me.loops.add(3 * len(faces))\n"
    "        me.loops.foreach_set('vertex_index', faces.ravel())\n"
    "        me.polygons.add(len(faces))\n"
    "        me.polygons.foreach_set('loop_start', np.arange(0, 3 * len(faces), 3, dtype=np.int32))\n"
    "        me.polygons.foreach_set('loop_total', np.full(len(faces), 3, dtype=np.int32))\n"
    "        me.polygons.foreach_set('use_smooth', np.ones(len(faces), dtype=bool))\n"
    "        me.update()\n"
    "        me.validate()\n"
    "        rgb = np.stack([v['red'], v['green'], v['blue']], axis=1) / 255.0\n"
    "        rgba = np.concatenate([srgb_to_linear(rgb), np.ones((len(v), 1))], axis=1).astype(np.float32)\n"
    "        col = me.color_attributes.new('Col', 'FLOAT_COLOR', 'POINT')\n"
    "        col.data.foreach_set('color', rgba.ravel())\n"
    "        me.materials.append(mat)\n"
    "        obj = bpy.data.objects.new(name[:-4], me)\n"
    "        coll.objects.link(obj)\n"
    "    bpy.context.view_layer.layer_collection.children['veggie_prototypes'].exclude = True\n"
    "    # The instances: a point cloud with per-point attributes, instanced by Geometry Nodes.\n"
    "    me = bpy.data.meshes.new('veggie_points')\n"
    "    me.vertices.add(len(pos))\n"
    "    me.vertices.foreach_set('co', pos.ravel())\n"
    "    me.attributes.new('veggie_id', 'INT', 'POINT').data.foreach_set('value', veggie)\n"
    "    me.attributes.new('veggie_rot', 'FLOAT_VECTOR', 'POINT').data.foreach_set('vector', euler.ravel())\n"
    "    me.attributes.new('veggie_scale', 'FLOAT_VECTOR', 'POINT').data.foreach_set('vector', scale.ravel())\n"
    "    if tint is not None:\n"
    "        me.attributes.new('veggie_tint', 'FLOAT_VECTOR', 'POINT').data.foreach_set('vector', tint.ravel())\n"
    "    points = bpy.data.objects.new('Veggie World', me)\n"
    "    scene.collection.objects.link(points)\n"
    "    tree = bpy.data.node_groups.new('veggie instances', 'GeometryNodeTree')\n"
    "    tree.inputs.new('NodeSocketGeometry', 'Geometry')\n"
    "    tree.outputs.new('NodeSocketGeometry', 'Geometry')\n"
    "    nodes, links = tree.nodes, tree.links\n"
    "    gin, gout = nodes.new('NodeGroupInput'), nodes.new('NodeGroupOutput')\n"
    "    inst = nodes.new('GeometryNodeInstanceOnPoints')\n"
    "    info = nodes.new('GeometryNodeCollectionInfo')\n"
    "    info.inputs['Collection'].default_value = coll\n"
    "    info.inputs['Separate Children'].default_value = True\n"
    "    info.inputs['Reset Children'].default_value = True\n"
    "    inst.inputs['Pick Instance'].default_value = True\n"
    "\n"
    "    def named(name, dtype):\n"
    "        node = nodes.new('GeometryNodeInputNamedAttribute')\n"
    "        node.data_type = dtype\n"
    "        node.inputs['Name'].default_value = name\n"
    "        return [s for s in node.outputs if s.enabled][0]\n"
    "\n"
    "    links.new(gin.outputs[0], inst.inputs['Points'])\n"
    "    links.new(info.outputs[0], inst.inputs['Instance'])\n"
    "    links.new(named('veggie_id', 'INT'), inst.inputs['Instance Index'])\n"
    "    links.new(named('veggie_rot', 'FLOAT_VECTOR'), inst.inputs['Rotation'])\n"
    "    links.new(named('veggie_scale', 'FLOAT_VECTOR'), inst.inputs['Scale'])\n"
    "    links.new(inst.outputs[0], gout.inputs[0])\n"
    "    points.modifiers.new('Veggie World', 'NODES').node_group = tree\n"
    "    # Our world's up onto Blender's +Z.\n"
    "    align = Vector(UP).normalized().rotation_difference(Vector((0, 0, 1))).to_matrix().to_4x4()\n"
    "    points.matrix_world = align\n"
    "    lo, hi = Vector(BOUNDS_LO), Vector(BOUNDS_HI)\n"
    "    centre = align @ ((lo + hi) / 2)\n"
    "    radius = max((hi - lo).length / 2, 1e-3)\n"
    "    # Sun and sky, as `veggie render` has them.\n"
    "    el, az = math.radians(SUN_ELEVATION), math.radians(SUN_AZIMUTH)\n"
    "    sun_dir = Vector((math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)))\n"
    "    sun = bpy.data.objects.new('Sun', bpy.data.lights.new('Sun', 'SUN'))\n"
    "    sun.data.energy = 3.0\n"
    "    sun.data.angle = math.radians(4.0)\n"
    "    sun.rotation_euler = (-sun_dir).to_track_quat('-Z', 'Y').to_euler()\n"
    "    scene.collection.objects.link(sun)\n"
    "    world = bpy.data.worlds.new('Veggie sky')\n"
    "    world.use_nodes = True\n"
    "    world.node_tree.nodes['Background'].inputs['Color'].default_value = (0.55, 0.7, 0.95, 1.0)\n"
    "    world.node_tree.nodes['Background'].inputs['Strength'].default_value = 0.8\n"
    "    scene.world = world\n"
    "    if LIGHT == 'capture':  # the colours as they are, sRGB out (Blender's default, Filmic, tone-maps them)\n"
    "        scene.view_settings.view_transform = 'Standard'\n"
    "    cam = bpy.data.objects.new('Camera', bpy.data.cameras.new('Camera'))\n"
    "    cam.data.sensor_fit = 'VERTICAL'\n"
    "    cam.data.angle = math.radians(FOV_DEG)\n"
    "    half = math.radians(FOV_DEG) / 2\n"
    "    narrow = min(half, math.atan(math.tan(half) * o['width'] / o['height']))\n"
    "    dist = 1.05 * radius / math.sin(narrow)\n"
    "    ce, ca = math.cos(math.radians(20.0)), math.cos(math.radians(-60.0))\n"
    "    eye = centre + dist * Vector((ce * ca, ce * math.sin(math.radians(-60.0)), math.sin(math.radians(20.0))))\n"
    "    cam.location = eye\n"
    "    cam.rotation_euler = (centre - eye).to_track_quat('-Z', 'Y').to_euler()\n"
    "    cam.data.clip_end = 10 * dist + 10 * radius\n"
    "    scene.collection.objects.link(cam)\n"
    "    scene.camera = cam\n"
    "    scene.render.engine = 'CYCLES'\n"
    "    scene.cycles.device = 'CPU'\n"
    "    scene.cycles.samples = o['samples']\n"
    "    scene.cycles.use_denoising = False\n"
    "    scene.render.resolution_x, scene.render.resolution_y = o['width'], o['height']\n"
    "    scene.render.resolution_percentage = 100\n"
    "    scene.render.filepath = o['out']\n"
    "    print('veggie: built %d instances of %d prototypes in %.2f s' % (len(pos), len(protos), "
    "__import__('time').time() - t0))\n"
    "    if o['save']:\n"
    "        bpy.ops.wm.save_as_mainfile(filepath=os.path.abspath(o['save']))\n"
    "    if o['render']:\n"
    "        t1 = __import__('time').time()\n"
    "        bpy.ops.render.render(write_still=True)\n"
    "        print('veggie: rendered %s in %.2f s' % (o['out'], __import__('time').time() - t1))\n"
    "\n"
    "\n"
    "if __name__ == '__main__':\n"
    "    if '--check' in sys.argv:\n"
    "        check()\n"
    "    else:\n"
    "        build(options())\n";

/* Appends text to a growing buffer; returns -1 on no memory. */
static int append(char **buf, size_t *len, size_t *cap, const char *text, size_t n) {
    if (*len + n + 1 > *cap) {
        size_t c = (*cap ? *cap : 4096);
        while (c < *len + n + 1)
            c *= 2;
        char *b = realloc(*buf, c);
        if (!b) return -1;
        *buf = b, *cap = c;
    }
    memcpy(*buf + *len, text, n);
    *len += n;
    (*buf)[*len] = 0;
    return 0;
}

/* A Python string literal's content: our paths must not carry quotes or backslashes. */
static int safe_path(const char *s) {
    return s && !strpbrk(s, "'\\\n");
}

vw_status vw_export_blender_script(const char *path, const vw_blender_options *o, vw_error *err) {
    if (!safe_path(o->instances) || !safe_path(o->prototypes_dir))
        return vw_error_set(err, VW_ERR_ARG, path,
                            "instance and prototype paths may not contain quotes or backslashes");
    float up[3] = {o->up[0], o->up[1], o->up[2]};
    if (up[0] == 0 && up[1] == 0 && up[2] == 0) up[2] = 1;
    char v_up[128], v_lo[128], v_hi[128], v_s[32], v_w[32], v_h[32];
    snprintf(v_up, sizeof v_up, "%.9g, %.9g, %.9g", up[0], up[1], up[2]);
    snprintf(v_lo, sizeof v_lo, "%.9g, %.9g, %.9g", o->lo[0], o->lo[1], o->lo[2]);
    snprintf(v_hi, sizeof v_hi, "%.9g, %.9g, %.9g", o->hi[0], o->hi[1], o->hi[2]);
    snprintf(v_s, sizeof v_s, "%d", o->samples > 0 ? o->samples : 16);
    snprintf(v_w, sizeof v_w, "%d", o->width > 0 ? o->width : 512);
    snprintf(v_h, sizeof v_h, "%d", o->height > 0 ? o->height : 512);
    const char *keys[] = {"@INSTANCES@", "@PROTOTYPES@", "@UP@",     "@LO@",   "@HI@",
                          "@SAMPLES@",   "@WIDTH@",      "@HEIGHT@", "@LIGHT@"};
    const char *vals[] = {o->instances,
                          o->prototypes_dir,
                          v_up,
                          v_lo,
                          v_hi,
                          v_s,
                          v_w,
                          v_h,
                          o->light == VW_LIGHT_CAPTURE ? "capture" : "sun"};
    enum { N_KEYS = sizeof keys / sizeof keys[0] };
    char *buf = NULL;
    size_t len = 0, cap = 0;
    const char *p = script_template;
    int bad = 0;
    while (*p && !bad) {
        const char *at = strchr(p, '@');
        if (!at) {
            bad = append(&buf, &len, &cap, p, strlen(p));
            break;
        }
        bad = append(&buf, &len, &cap, p, (size_t)(at - p));
        int k = 0;
        while (k < N_KEYS && strncmp(at, keys[k], strlen(keys[k])) != 0)
            k++;
        if (k < N_KEYS) {
            bad = bad || append(&buf, &len, &cap, vals[k], strlen(vals[k]));
            p = at + strlen(keys[k]);
        } else {
            bad = bad || append(&buf, &len, &cap, "@", 1);
            p = at + 1;
        }
    }
    if (bad) {
        free(buf);
        return vw_error_set(err, VW_ERR_NOMEM, path, "no memory");
    }
    vw_status s = vw_write_file(path, buf, len, err);
    free(buf);
    return s;
}
