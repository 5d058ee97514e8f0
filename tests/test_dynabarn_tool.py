"""tools/dynabarn.py: the DynaBARN world files and compiled Gazebo plugins read back."""

import csv
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
import dynabarn  # noqa: E402

# the challenge's shape, with its flaw: ``<pose frame=>`` is not well-formed XML
WORLD = """<?xml version="1.0" ?>
<sdf version="1.6"><world name="default">
    <model name='easylibobs_7'>
      <static>1</static>
      <pose frame=''>-0.225000 0.075000 0.000000 0.000000 0.000000 0.000000</pose>
      <link name='link'><collision name='collision'><geometry>
            <cylinder>
                <radius>0.5000</radius>
                 <length> 1 </length>
            </cylinder></geometry></collision></link>
      <plugin name='easylibobs_7' filename='libobs_7.so'/>
    </model>
      <model name="back_wall">
      <static>1</static>\\   <pose frame=>-10 0 .5 0 0 0</pose>        <link name="box_link">
	<collision name='collision'><geometry><box>
                <size>.5 20 1</size>
              </box></geometry></collision></link>
      </model>
</world></sdf>
"""

# a plugin of the generator's shape (create_plugin_polynomial.py), with Gazebo's classes
# declared only: the converter reads the constants the unoptimised code passes to them
PLUGIN = """#include <string>
namespace ignition { namespace math { inline namespace v4 {
template <typename T> struct Vector3 { Vector3(const T &, const T &, const T &); ~Vector3(); };
template <typename T> struct Quaternion { Quaternion(const T &, const T &, const T &); };
}}}
namespace gazebo { namespace common {
struct PoseKeyFrame {
  void Translation(const ignition::math::Vector3<double> &);
  void Rotation(const ignition::math::Quaternion<double> &);
};
struct PoseAnimation {
  PoseAnimation(const std::string &, double, bool);
  PoseKeyFrame *CreateKeyFrame(double);
};
}
struct obs_7 { void Load(int, int); };
void obs_7::Load(int, int) {
  common::PoseAnimation *anim = new common::PoseAnimation("obs_7", 4.5, true);
  common::PoseKeyFrame *key;
  key = anim->CreateKeyFrame(0.0);
  key->Translation(ignition::math::Vector3<double>(1.25, -2.5, 0));
  key->Rotation(ignition::math::Quaternion<double>(0, 0, 0));
  key = anim->CreateKeyFrame(2.25);
  key->Translation(ignition::math::Vector3<double>(-3.75, 0, 0));
  key->Rotation(ignition::math::Quaternion<double>(0, 0, 0));
  key = anim->CreateKeyFrame(4.5);
  key->Translation(ignition::math::Vector3<double>(0.5, 8.0, 0));
  key->Rotation(ignition::math::Quaternion<double>(0, 0, 0));
}
}
"""


def _checkout(tmp_path, world=WORLD):
    root = tmp_path / "challenge"
    worlds = root / "jackal_helper" / "worlds" / "DynaBARN"
    plugins = root / "jackal_helper" / "plugins"
    worlds.mkdir(parents=True)
    plugins.mkdir(parents=True)
    (worlds / "world_0.world").write_text(world)
    (root / "LICENSE").write_text("MIT License\n\nCopyright (c) 2022 Zifan Xu\n")
    return root, plugins


def test_a_world_file_gives_its_cylinders_and_walls(tmp_path):
    path = tmp_path / "w.world"
    path.write_text(WORLD)
    obstacles, walls = dynabarn.read_world(path)
    assert obstacles == [("easylibobs_7", "libobs_7.so", 0.5)]
    assert walls == [dynabarn.Wall("back_wall", (-10.25, -10.0, -9.75, 10.0))]


def test_a_moving_model_that_is_no_cylinder_is_refused_with_one_message(tmp_path, capsys):
    root, _ = _checkout(tmp_path, WORLD.replace("<cylinder>", "<sphere>"))
    assert dynabarn.main([str(root), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert (
        err.startswith("dynabarn: error: ")
        and "model 'easylibobs_7' moves but is not a cylinder" in err
    )
    assert len(err.splitlines()) == 1 and not (tmp_path / "out").exists()


@pytest.mark.skipif(
    not (shutil.which("g++") and shutil.which("objdump")), reason="needs g++ and objdump"
)
def test_the_key_frames_are_read_back_from_a_compiled_plugin(tmp_path):
    root, plugins = _checkout(tmp_path)
    (tmp_path / "obs.cc").write_text(PLUGIN)
    so, cc = str(plugins / "libobs_7.so"), str(tmp_path / "obs.cc")
    subprocess.run(["g++", "-O0", "-fPIC", "-shared", "-o", so, cc], check=True)
    out = tmp_path / "out"
    counts = dynabarn.convert(root, out, worlds=1)
    assert counts == {"worlds": 1, "obstacles": 1, "plugins": 1, "frames": 3}
    rows = list(csv.reader(open(out / "keyframes.csv")))
    assert rows == [
        ["plugin", "length_s", "loop", "time_s", "x", "y"],
        ["libobs_7", "4.5", "1", "0", "1.25", "-2.5"],
        ["libobs_7", "4.5", "1", "2.25", "-3.75", "0"],
        ["libobs_7", "4.5", "1", "4.5", "0.5", "8"],
    ]
    assert list(csv.reader(open(out / "worlds.csv")))[1] == ["0", "0", "libobs_7", "0.5"]
    assert list(csv.reader(open(out / "walls.csv")))[1] == [
        "0", "back_wall", "-10.25", "-10", "-9.75", "10"
    ]  # fmt: skip
    assert (out / "LICENSE").read_text().startswith("MIT License")
