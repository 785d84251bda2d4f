"""Paper 2's world: the room and toys (scene), the renderer (render), the phases and designed
motions (tasks), NAO's kinematics and camera (robot), contact physics and the neck PID
(physics: one 440-step imitative interaction cycle; the only module that needs pymunk), the
recorded dataset (dataset), the contact sheet (figures), streaming a cycle to rerun (stream), and
the ``world`` and ``dataset`` commands (commands). ``docs/world.md`` describes the world."""
