"""Materials that render the add-on's volumes right away: a Principled Volume reading `density`,
with `color` for marble and `velocity` (its direction as colour) for curl noise."""

import bpy


def _principled(name, density_scale):
    """A new material with a Principled Volume into the output; returns (material, node)."""
    material = bpy.data.materials.new(name)
    material.use_nodes = True
    nodes = material.node_tree.nodes
    nodes.clear()
    output = nodes.new("ShaderNodeOutputMaterial")
    volume = nodes.new("ShaderNodeVolumePrincipled")
    volume.inputs["Density"].default_value = density_scale
    volume.inputs["Density Attribute"].default_value = "density"
    volume.location = (-300, 0)
    material.node_tree.links.new(volume.outputs["Volume"], output.inputs["Volume"])
    return material, volume


def cloud_material(density_scale):
    """White cloud: density from the `density` grid, scaled by density_scale."""
    material, volume = _principled("vdbnoise Cloud", density_scale)
    volume.inputs["Color"].default_value = (1.0, 1.0, 1.0, 1.0)
    return material


def marble_material(density_scale):
    """Marble: density from `density`, colour from the Vec3 `color` grid (times white)."""
    material, volume = _principled("vdbnoise Marble", density_scale)
    volume.inputs["Color"].default_value = (1.0, 1.0, 1.0, 1.0)
    volume.inputs["Color Attribute"].default_value = "color"
    return material


def field_material(density_scale, curl):
    """A noise field: density from `density` (for curl noise the normalised speed |v|/max|v|);
    for curl noise the colour shows the direction of `velocity` (|normalize(v)|)."""
    material, volume = _principled("vdbnoise Noise Field", density_scale)
    volume.inputs["Color"].default_value = (1.0, 1.0, 1.0, 1.0)
    if curl:
        tree = material.node_tree
        attribute = tree.nodes.new("ShaderNodeAttribute")
        attribute.attribute_type = "GEOMETRY"
        attribute.attribute_name = "velocity"
        attribute.location = (-900, 0)
        normalize = tree.nodes.new("ShaderNodeVectorMath")
        normalize.operation = "NORMALIZE"
        normalize.location = (-700, 0)
        absolute = tree.nodes.new("ShaderNodeVectorMath")
        absolute.operation = "ABSOLUTE"
        absolute.location = (-500, 0)
        tree.links.new(attribute.outputs["Vector"], normalize.inputs[0])
        tree.links.new(normalize.outputs["Vector"], absolute.inputs[0])
        tree.links.new(absolute.outputs["Vector"], volume.inputs["Color"])
    return material
