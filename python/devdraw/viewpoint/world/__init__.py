"""Paper 2's world: the room and toys (scene), the renderer (render), the phases and designed
motions (tasks), NAO's kinematics and camera (robot), contact physics and the neck PID
(physics: one 440-step imitative interaction cycle), and the recorded dataset (dataset)."""
