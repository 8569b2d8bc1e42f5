"""Scene folders the command-line checks share (imported by check_resume.py and
check_report_rebuild.py, which run with this folder first on sys.path)."""
import os
import subprocess


def write_msh_scene(exe, sample, folder, mesh_name):
    """Meshes the body of the scene file `sample` to folder/mesh_name with `impactwall mesh` and
    writes folder/scene.toml: the same scene, its [bodies.geometry] replaced by that .msh file
    named by a relative path. Returns None, or the error text when the meshing failed."""
    os.makedirs(folder, exist_ok=True)
    proc = subprocess.run([exe, "mesh", sample, "-o", os.path.join(folder, mesh_name)],
                          capture_output=True, text=True)
    if proc.returncode != 0:
        return "impactwall mesh: exit %d: %s" % (proc.returncode, proc.stderr.strip())
    with open(sample) as f:
        text = f.read()
    start = text.index("[bodies.geometry]")
    end = text.index("\n\n", start)
    text = text[:start] + '[bodies.geometry]\ntype = "msh"\nfile = "%s"' % mesh_name + text[end:]
    with open(os.path.join(folder, "scene.toml"), "w") as f:
        f.write(text)
    return None
