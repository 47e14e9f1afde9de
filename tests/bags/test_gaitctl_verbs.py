"""``gaitctl record``, ``bag info``, ``bag recover`` and ``analyze`` as a user runs them."""

from __future__ import annotations

from collections.abc import Callable
import json
from pathlib import Path
import subprocess
import sys
from typing import Any

from gait_experiments.bag import BagReader
import pytest

ROOT = Path(__file__).resolve().parents[2]
GAITCTL = ROOT / 'ros2_ws' / 'install' / 'gait_bringup' / 'lib' / 'gait_bringup' / 'gaitctl'


def gaitctl(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, str(GAITCTL), *args], capture_output=True,
                          text=True, timeout=60, check=False)


@pytest.mark.ros
def test_record_for_a_duration_then_info_and_analyze(
        spawn: Callable[..., Any], ros_domain_id: int, tmp_path: Path,
        wait_until: Callable[..., None]) -> None:
    bag_dir = tmp_path / 'rec'
    record = spawn([sys.executable, str(GAITCTL), 'record', '--topics', '/traffic_0', '-o',
                    str(bag_dir), '--duration', '4', '--context', 'operator=test'])
    traffic = spawn([sys.executable, '-m', 'gait_experiments.traffic', '--rate', '200',
                     '--duration', '1', '--wait-subscribers', '1'])
    wait_until(lambda: not record.alive(), 30, what='gaitctl record to stop')
    assert record.popen.returncode == 0, record.output()
    assert f'recording into {bag_dir}' in record.output()
    assert 'published 200' in traffic.output()
    with BagReader(bag_dir) as bag:
        assert bag.message_counts() == {'/traffic_0': 200}
        assert bag.custom_data['operator'] == 'test'
    info = gaitctl('bag', 'info', str(bag_dir))
    assert info.returncode == 0
    assert 'Messages:          200' in info.stdout
    assert 'Topic: /traffic_0 | Type: sensor_msgs/msg/JointState | Count: 200' in info.stdout
    analysis = gaitctl('analyze', str(bag_dir), '--json', '--no-figures')
    assert analysis.returncode == 0, analysis.stderr
    summary = json.loads(analysis.stdout)
    assert summary['measured_net'] is None
    assert any('no odometry' in w for w in summary['warnings'])
    assert (tmp_path / 'rec_analysis' / 'summary.json').is_file()


def test_verbs_report_bad_input(tmp_path: Path) -> None:
    from gait_experiments.bag import BagWriter

    (tmp_path / 'junk').mkdir()
    (tmp_path / 'taken').mkdir()
    (tmp_path / 'taken' / 'notes.txt').write_text('an earlier experiment')
    with BagWriter(tmp_path / 'empty') as bag:  # a recording during which nothing came
        bag.add_topic('/odom', 'nav_msgs/msg/Odometry')
    # A bad bag or a failed recording exits 1, a bad argument 2; one line each.
    for args, needle, code in (
            (['bag', 'info', str(tmp_path / 'junk')], 'no metadata.yaml', 1),
            (['bag', 'recover', str(tmp_path / 'junk')], 'no .mcap file', 1),
            (['analyze', str(tmp_path / 'junk')], 'not a rosbag2 bag', 1),
            (['analyze', str(tmp_path / 'empty')], 'holds no messages: nothing to analyse', 1),
            (['record', '-o', str(tmp_path / 'taken'), '--duration', '0.1'],
             'exists already and is not an empty directory', 1),
            (['record', '--context', 'novalue', '-o', str(tmp_path / 'r'),
              '--duration', '0.1'], 'KEY=VALUE', 2),
            (['record', '-o', str(tmp_path / 'r'), '--duration', '-1'],
             "argument --duration: must be a number of seconds in (0, 1e+09], got '-1'", 2)):
        result = gaitctl(*args)
        assert result.returncode == code, (args, result.stdout, result.stderr)
        assert needle in result.stderr, result.stderr
        assert 'Traceback' not in result.stderr
        # Nothing claims to record into a bag that was never opened.
        assert 'recording into' not in result.stderr, result.stderr
    assert not (tmp_path / 'r').exists()


@pytest.mark.ros
def test_record_says_recording_only_once_the_bag_is_open(ros_domain_id: int,
                                                         tmp_path: Path) -> None:
    (tmp_path / 'a_file').write_text('not a directory')
    failed = gaitctl('record', '-o', str(tmp_path / 'a_file' / 'bag'), '--duration', '0.5')
    assert failed.returncode == 1, failed.stderr
    assert 'cannot create bag directory' in failed.stderr, failed.stderr
    assert 'recording into' not in failed.stderr, failed.stderr
    ok = gaitctl('record', '-o', str(tmp_path / 'bag'), '--duration', '0.5')
    assert ok.returncode == 0, ok.stderr
    assert ok.stderr.count('recording into') == 1, ok.stderr
    assert ok.stderr.index('recording into') < ok.stderr.index('written to'), ok.stderr
