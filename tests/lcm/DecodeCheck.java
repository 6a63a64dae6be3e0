// Decodes the first graspflow_msgs.grasp_plan_t on a channel with the generated Java classes
// (graspflow_msgs.jar, what lcm-spy decodes with) and prints its fields for the C++ test.
//   java -cp graspflow_msgs.jar:lcm.jar:DIR DecodeCheck URL CHANNEL
import graspflow_msgs.grasp_plan_t;
import lcm.lcm.LCM;
import lcm.lcm.LCMDataInputStream;
import lcm.lcm.LCMSubscriber;

public class DecodeCheck implements LCMSubscriber {
  private boolean done = false;

  public static void main(String[] args) throws Exception {
    LCM lcm = new LCM(args[0]);
    DecodeCheck check = new DecodeCheck();
    lcm.subscribe(args[1], check);
    synchronized (check) {
      long end = System.currentTimeMillis() + 30000;
      while (!check.done && System.currentTimeMillis() < end) check.wait(100);
    }
    System.exit(check.done ? 0 : 1);
  }

  public synchronized void messageReceived(LCM lcm, String channel, LCMDataInputStream in) {
    if (done) return;
    try {
      grasp_plan_t m = new grasp_plan_t(in);
      System.out.println("seq=" + m.header.seq + " sender=" + m.header.sender + " candidates=" + m.num_candidates
          + " base_x=" + m.candidates[0].base_position[0] + " feasible=" + m.candidates[1].feasible
          + " rejected=" + m.candidates[0].rejected_because);
      done = true;
      notifyAll();
    } catch (java.io.IOException e) {
      System.out.println("decode failed: " + e);
    }
  }
}
