"""The integer codes shared by the host and the kernels: one table, plain ints, no Warp.

The kernels import these names (Warp treats a module-level int as a compile-time constant);
the packer, the rasterizer's front end, the optics bench and the diagrams import the same
names, so no number is kept equal by hand on the two sides of the host/kernel line.
Each family is also given as a name → code mapping for the host.
"""

# Shapes (ShapeK.kind)
SHAPE_SPHERE = 0
SHAPE_PLANE = 1
SHAPE_BOX = 2
SHAPE_PRISM = 3
SHAPE_LENS = 4
SHAPE_HALFSPACE = 5      # the side of a plane opposite its normal: one flat interface
SHAPES = {"sphere": SHAPE_SPHERE, "plane": SHAPE_PLANE, "box": SHAPE_BOX,
          "prism": SHAPE_PRISM, "lens": SHAPE_LENS, "halfspace": SHAPE_HALFSPACE}

# Lights (LightK.kind)
LIGHT_POINT = 0
LIGHT_SPOT = 1
LIGHT_DIRECTIONAL = 2
LIGHT_RECT = 3
LIGHT_SPHERE = 4
LIGHT_BEAM = 5

# Beam cross-sections (LightK.shape)
BEAM_ROUND = 0
BEAM_SLIT = 1
BEAMS = {"round": BEAM_ROUND, "slit": BEAM_SLIT}

# Textures (MaterialK.tex_kind)
TEX_NONE = 0
TEX_CHECKER = 1
TEX_IMAGE = 2

# Backgrounds (SceneK.bg_kind)
BG_BLACK = 0
BG_CONSTANT = 1
BG_IMAGE = 2
BACKGROUNDS = {"black": BG_BLACK, "constant": BG_CONSTANT, "image": BG_IMAGE}

# n(λ) models (MaterialK.ior_kind); spectral.physics.dispersion writes its params() with them
IOR_CONSTANT = 0
IOR_CAUCHY = 1
IOR_SELLMEIER = 2

# Cameras (CameraK.kind)
CAMERA_PERSPECTIVE = 0
CAMERA_ORTHOGRAPHIC = 1
CAMERA_THIN_LENS = 2
CAMERAS = {"perspective": CAMERA_PERSPECTIVE, "orthographic": CAMERA_ORTHOGRAPHIC,
           "thin_lens": CAMERA_THIN_LENS}

# Pixel filters (CameraK.filter)
FILTER_BOX = 0
FILTER_GAUSSIAN = 1
FILTERS = {"box": FILTER_BOX, "gaussian": FILTER_GAUSSIAN}

# Distance attenuation of the lights' part (SceneK.atten_mode): none, 1/d², eq. (5) 1/(R + k)
ATTEN_NONE = 0
ATTEN_INVERSE_SQUARE = 1
ATTEN_EQ5 = 2
ATTENUATIONS = {"none": ATTEN_NONE, "inverse_square": ATTEN_INVERSE_SQUARE, "eq5": ATTEN_EQ5}

# Triangle flags (MeshK.face_flags, bits)
FACE_SMOOTH = 1      # interpolate the vertex normals of eq. (6)
FACE_CLOSED = 2      # the mesh is watertight: its inside is a medium

# Triangle meshes' ray queries (MeshK.bvh_kind): this project's 4-wide BVH, or Warp's
MESH_BVH_WIDE = 0
MESH_BVH_WARP = 1
MESH_BVHS = {"wide": MESH_BVH_WIDE, "warp": MESH_BVH_WARP}

# Raster shading methods
SHADE_FLAT = 0
SHADE_GOURAUD = 1
SHADE_PHONG = 2
SHADINGS = {"flat": SHADE_FLAT, "gouraud": SHADE_GOURAUD, "phong": SHADE_PHONG}

# What a surface does to a ray (kernels.interface.SurfaceEvent.kind and the optics bench's
# event kinds); REFLECT and REFRACT double as the names of a split's two branches.
EVENT_REFLECT = 0
EVENT_REFRACT = 1
EVENT_TIR = 2
EVENT_ABSORB = 3
EVENT_ESCAPE = 4
EVENT_SPLIT = 5      # reflected and refracted branches (never written as a path event)
EVENT_NAMES = ("reflect", "refract", "tir", "absorb", "escape")

# Light tracing: which light paths a photon splats (kernels.light_trace)
PHOTONS_ALL = 0          # every light → ... → diffuse → eye path (integrator "light")
PHOTONS_CAUSTIC = 1      # only paths with >= 1 event before the diffuse hit ("both")
PHOTONS_DELTA_CAUSTIC = 2  # those, from the delta lights alone ("path+light": the path
                           # tracer finds an area light's light through glass itself)

# Fixed sizes
N_HERO = 4           # wavelengths per camera sample or photon (Wilkie et al. 2014)
MAX_MEDIA = 4        # nested media a ray can be inside at once
GUIDE_CELLS = 512    # equal cells of u in a light's wavelength guide table (SceneK.light_guide)
WHITTED_STACK = 24   # entries of the Whitted tracer's branch stack (kernels.whitted): a tree of
                     # b branches an event needs 1 + (b − 1)·max_depth of them

# Rasterizer
NO_XY = 1 << 30      # screen x (and y) of a vertex the kernels cannot project (behind the near
                     # plane or beyond the guard band): its triangles go to the host's clipper
